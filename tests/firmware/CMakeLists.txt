# Firmware suite (label `firmware`, docs/onboard.md): on the README's certified mission, export the
# design the mission produces at test time, cross-build the freestanding step for the STM32F405 and
# build it for the host from the same sources, fly the mission on QEMU (netduinoplus2, -icount
# shift=0 so SysTick counts instructions) and on the host, and check both flights against each
# other, against the double TubeMpc and against the mission's summary (firmware_check.cpp).
# Missing tools (arm-none-eabi-*, qemu-system-arm) make the tests fail, never skip.
add_executable(tubewalk_firmware_check firmware_check.cpp)
target_link_libraries(tubewalk_firmware_check PRIVATE tubewalk::runtime nlohmann_json::nlohmann_json tubewalk_warnings)

if(NOT TUBEWALK_BUILD_APPS)
  return()
endif()
set(_fw ${PROJECT_BINARY_DIR}/firmware)
set(_src ${PROJECT_SOURCE_DIR})
get_target_property(_eigen Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
list(GET _eigen 0 _eigen)

# A fresh design every run: `tubewalk mission` reuses a design.json of the same problem hash in
# its output folder, which would hide changes of the design code.
add_test(NAME firmware.clean COMMAND ${CMAKE_COMMAND} -E rm -rf ${_fw}/mission)
add_test(NAME firmware.mission
         COMMAND tubewalk_cli mission ${_src}/examples/missions/crazyflie_forward.yaml --out ${_fw}/mission --no-plots)
add_test(NAME firmware.export
         COMMAND tubewalk_cli export ${_fw}/mission/design.json --reference ${_fw}/mission/reference.csv --out ${_fw}/export)
add_test(NAME firmware.build_arm
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${_src} -DBUILD_DIR=${_fw}/arm -DEXPORT_DIR=${_fw}/export -DEIGEN_DIR=${_eigen}
                 -DTOOLCHAIN=${_src}/cmake/arm-none-eabi.cmake -P ${CMAKE_CURRENT_SOURCE_DIR}/build_firmware.cmake)
add_test(NAME firmware.build_host
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${_src} -DBUILD_DIR=${_fw}/host -DEXPORT_DIR=${_fw}/export -DEIGEN_DIR=${_eigen}
                 -DC_COMPILER=${CMAKE_C_COMPILER} -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/build_firmware.cmake)
add_test(NAME firmware.qemu_flight
         COMMAND ${CMAKE_COMMAND} -DLOG=${_fw}/emulated.log -DSTDOUT=${_fw}/qemu.stdout -DPROGRAM=qemu-system-arm -DTIMEOUT=600
                 "-DARGS=-M;netduinoplus2;-nographic;-monitor;none;-chardev;file,id=semihosting,path=${_fw}/emulated.log;-semihosting-config;enable=on,target=native,chardev=semihosting;-icount;shift=0;-kernel;${_fw}/arm/tw_fly.elf"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/run_logged.cmake)
add_test(NAME firmware.host_flight
         COMMAND ${CMAKE_COMMAND} -DLOG=${_fw}/host.log -DPROGRAM=${_fw}/host/tw_fly_host
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/run_logged.cmake)
add_test(NAME firmware.no_heap_link
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${_fw}/arm -DTARGET=tw_malloc_probe -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_link_failure.cmake)
set_tests_properties(firmware.no_heap_link PROPERTIES FIXTURES_REQUIRED fw_arm)
add_test(NAME firmware.check
         COMMAND tubewalk_firmware_check --design ${_fw}/mission/design.json --reference ${_fw}/mission/reference.csv
                 --emulated ${_fw}/emulated.log --host ${_fw}/host.log --summary ${_fw}/summary.json)
set_tests_properties(firmware.clean PROPERTIES FIXTURES_SETUP fw_clean)
set_tests_properties(firmware.mission PROPERTIES FIXTURES_REQUIRED fw_clean FIXTURES_SETUP fw_mission)
set_tests_properties(firmware.export PROPERTIES FIXTURES_REQUIRED fw_mission FIXTURES_SETUP fw_export)
set_tests_properties(firmware.build_arm PROPERTIES FIXTURES_REQUIRED fw_export FIXTURES_SETUP fw_arm)
set_tests_properties(firmware.build_host PROPERTIES FIXTURES_REQUIRED fw_export FIXTURES_SETUP fw_host)
set_tests_properties(firmware.qemu_flight PROPERTIES FIXTURES_REQUIRED fw_arm FIXTURES_SETUP fw_emulated)
set_tests_properties(firmware.host_flight PROPERTIES FIXTURES_REQUIRED fw_host FIXTURES_SETUP fw_host_log)
set_tests_properties(firmware.check PROPERTIES FIXTURES_REQUIRED "fw_mission;fw_emulated;fw_host_log")
set_tests_properties(firmware.clean firmware.mission firmware.export firmware.build_arm firmware.build_host firmware.qemu_flight
                     firmware.host_flight firmware.no_heap_link firmware.check PROPERTIES LABELS "firmware;slow" TIMEOUT 900)
