# libFuzzer targets (decision 77). Two modes:
#  - TUBEWALK_FUZZ=ON (preset `fuzz`, clang-14): builds the fuzz executables with
#    -fsanitize=fuzzer,address,undefined (the whole project is compiled with fuzzer-no-link + ASan
#    + UBSan, see the top-level CMakeLists.txt).
#  - normal build: registers ctest tests (label `fuzz`) that build that tree once (fixture) and run
#    each target for a bounded time on a seed corpus from examples/ and tests/fuzz/seeds/.
set(TUBEWALK_FUZZ_TARGETS problem mission design reference graph)

if(TUBEWALK_FUZZ)
  add_custom_target(tubewalk_fuzz_targets)
  foreach(t IN LISTS TUBEWALK_FUZZ_TARGETS)
    add_executable(fuzz_${t} fuzz_${t}.cpp)
    target_compile_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
    target_compile_definitions(fuzz_${t} PRIVATE TUBEWALK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    add_dependencies(tubewalk_fuzz_targets fuzz_${t})
  endforeach()
  target_link_libraries(fuzz_problem PRIVATE tubewalk::graph)
  target_link_libraries(fuzz_graph PRIVATE tubewalk::graph)
  target_link_libraries(fuzz_mission PRIVATE tubewalk::planning)
  target_link_libraries(fuzz_design PRIVATE tubewalk::core)
  target_link_libraries(fuzz_reference PRIVATE tubewalk::core)
  return()
endif()

find_program(TUBEWALK_CLANGXX clang++-14)
find_program(TUBEWALK_CLANG clang-14)
set(TUBEWALK_FUZZ_SECONDS 10 CACHE STRING "Seconds each libFuzzer target runs under ctest -L fuzz")
if(NOT TUBEWALK_CLANGXX OR NOT TUBEWALK_CLANG)
  message(STATUS "clang-14 not found: the fuzz tests (ctest -L fuzz) are not registered")
  return()
endif()
set(fuzz_bin ${PROJECT_BINARY_DIR}/fuzz)
set(run ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.sh)
add_test(NAME fuzz.build
         COMMAND bash ${run} build ${PROJECT_SOURCE_DIR} ${fuzz_bin} ${TUBEWALK_CLANG} ${TUBEWALK_CLANGXX})
set_tests_properties(fuzz.build PROPERTIES LABELS fuzz FIXTURES_SETUP tubewalk_fuzz_bin TIMEOUT 1500)
set(seeds_problem ${PROJECT_SOURCE_DIR}/examples/problems)
set(seeds_graph ${CMAKE_CURRENT_SOURCE_DIR}/seeds/graph)
set(seeds_mission ${PROJECT_SOURCE_DIR}/examples/missions)
set(seeds_design ${CMAKE_CURRENT_SOURCE_DIR}/seeds/design)
set(seeds_reference ${CMAKE_CURRENT_SOURCE_DIR}/seeds/reference)
foreach(t IN LISTS TUBEWALK_FUZZ_TARGETS)
  add_test(NAME fuzz.${t} COMMAND bash ${run} run ${fuzz_bin} ${t} ${TUBEWALK_FUZZ_SECONDS} ${seeds_${t}})
  set_tests_properties(fuzz.${t} PROPERTIES LABELS fuzz FIXTURES_REQUIRED tubewalk_fuzz_bin
                       TIMEOUT 300 RUN_SERIAL TRUE)
endforeach()
