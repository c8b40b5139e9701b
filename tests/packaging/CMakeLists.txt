# Packaging test: `cmake --install` of this build tree into a temporary prefix, then a downstream
# project (consumer/) finds it with find_package(tubewalk), links tubewalk::core and
# tubewalk::graph, and runs. Needs every installed target built (`cmake --build <dir>`).
set(_pkg_flags "")
if(TUBEWALK_SANITIZE)
  set(_pkg_flags "-fsanitize=address,undefined")
endif()
add_test(NAME packaging.find_package_consumer
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${PROJECT_BINARY_DIR}
    -DCONSUMER_SOURCE=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/work
    -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
    -DEXTRA_FLAGS=${_pkg_flags}
    -DPROBLEM=${PROJECT_SOURCE_DIR}/examples/problems/crazyflie_forward.yaml
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run_packaging.cmake)
set_tests_properties(packaging.find_package_consumer PROPERTIES LABELS "packaging" TIMEOUT 900)
