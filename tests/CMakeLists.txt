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
add_subdirectory(fuzz)
