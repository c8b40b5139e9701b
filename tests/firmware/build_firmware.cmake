# ctest step: configure and build firmware/ (a standalone project) into BUILD_DIR, cross
# (TOOLCHAIN given: arm-none-eabi, tw_fly.elf) or for the host (tw_fly_host). Fails loudly when a
# tool is missing: the firmware suite must not skip (scripts/install-deps.sh installs them).
# -D SOURCE_DIR=<repo> -D BUILD_DIR=<dir> -D EXPORT_DIR=<dir> -D EIGEN_DIR=<dir> [-D TOOLCHAIN=<file>]
# [-D C_COMPILER=...] [-D CXX_COMPILER=...] [-D OPTIMIZE=-O2]
if(TOOLCHAIN)
  foreach(tool arm-none-eabi-gcc arm-none-eabi-g++ arm-none-eabi-size)
    find_program(_found_${tool} ${tool})
    if(NOT _found_${tool})
      message(FATAL_ERROR "${tool} not found: install the cross toolchain (gcc-arm-none-eabi, "
                          "libnewlib-arm-none-eabi, libstdc++-arm-none-eabi-newlib) with scripts/install-deps.sh")
    endif()
  endforeach()
endif()
if(NOT OPTIMIZE)
  set(OPTIMIZE -O2)
endif()
set(_args -S ${SOURCE_DIR}/firmware -B ${BUILD_DIR} -DTW_EXPORT_DIR=${EXPORT_DIR} -DTW_EIGEN_INCLUDE_DIR=${EIGEN_DIR}
          -DTW_WERROR=ON -DTW_OPTIMIZE=${OPTIMIZE})
if(TOOLCHAIN)
  list(APPEND _args -DCMAKE_TOOLCHAIN_FILE=${TOOLCHAIN})
else()
  list(APPEND _args -DCMAKE_C_COMPILER=${C_COMPILER} -DCMAKE_CXX_COMPILER=${CXX_COMPILER})
endif()
execute_process(COMMAND ${CMAKE_COMMAND} ${_args} RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "configuring firmware/ in ${BUILD_DIR} failed (${rc})")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${BUILD_DIR} RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "building firmware/ in ${BUILD_DIR} failed (${rc})")
endif()
