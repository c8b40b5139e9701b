add_library(tubewalk_test_support INTERFACE)
target_include_directories(tubewalk_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(tubewalk_test_support INTERFACE Eigen3::Eigen GTest::gtest)
target_compile_definitions(tubewalk_test_support INTERFACE
  TUBEWALK_SOURCE_DIR="${PROJECT_SOURCE_DIR}" TUBEWALK_BINARY_DIR="${PROJECT_BINARY_DIR}"
  TUBEWALK_BENCH_DATA_DIR="${PROJECT_SOURCE_DIR}/bench/data")

add_subdirectory(core)
add_subdirectory(graph)
add_subdirectory(packaging)
add_subdirectory(design)
add_subdirectory(sets)
add_subdirectory(runtime)
add_subdirectory(planning)
add_subdirectory(missions)
add_subdirectory(python)
add_subdirectory(firmware)
add_subdirectory(cluster)
add_subdirectory(integration)
add_subdirectory(fuzz)

# ctest -j schedules the longest tests first when it knows their times (Testing/Temporary/
# CTestCostData.txt, written after each run). A fresh tree has none, so it starts from the times
# measured in a CI run (ctest_costs_release.txt, ctest_costs_asan.txt: name, runs, seconds); the
# first run then does not end with one core idle behind a long test that started last. ctest
# rewrites the file after every run (decision 146).
if(TUBEWALK_SANITIZE)
  set(_costs ${CMAKE_CURRENT_SOURCE_DIR}/ctest_costs_asan.txt)
else()
  set(_costs ${CMAKE_CURRENT_SOURCE_DIR}/ctest_costs_release.txt)
endif()
if(EXISTS ${_costs} AND NOT EXISTS ${PROJECT_BINARY_DIR}/Testing/Temporary/CTestCostData.txt)
  configure_file(${_costs} ${PROJECT_BINARY_DIR}/Testing/Temporary/CTestCostData.txt COPYONLY)
endif()
