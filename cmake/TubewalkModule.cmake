# tubewalk_add_module(NAME
#   SOURCES  a.cpp b.cpp         (may be empty: the module is then a header-only INTERFACE target)
#   PUBLIC_DEPS   ...            (targets whose types appear in the public headers)
#   PRIVATE_DEPS  ...)           (everything else: third-party solvers, parsers)
# Creates target tubewalk_<NAME> with alias tubewalk::<NAME>, include dir <NAME>/include, and
# installs it into the tubewalkTargets export set.
function(tubewalk_add_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  set(target tubewalk_${name})
  if(ARG_SOURCES)
    add_library(${target} ${ARG_SOURCES})
    target_include_directories(${target}
      PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
             $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
      PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
    target_link_libraries(${target} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS}
                          $<BUILD_INTERFACE:tubewalk_warnings>)
    target_compile_features(${target} PUBLIC cxx_std_20)
    set_target_properties(${target} PROPERTIES OUTPUT_NAME tubewalk_${name}
                          VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
  else()
    add_library(${target} INTERFACE)
    target_include_directories(${target}
      INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
    target_link_libraries(${target} INTERFACE ${ARG_PUBLIC_DEPS})
    target_compile_features(${target} INTERFACE cxx_std_20)
  endif()
  add_library(tubewalk::${name} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name})
  install(TARGETS ${target} EXPORT tubewalkTargets
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()

# tubewalk_test_opt_flags(SOURCES...): TUBEWALK_TEST_OPT_FLAGS on these sources (decision 146).
# GCC's flow warnings depend on the optimiser: at -O1 it reports Eigen's own code inlined into the
# tests (DenseStorage copies as maybe-uninitialized, coefficient writes as potential null
# dereferences), false positives the -O3 build of the same sources does not show. Source options
# come after the target's and tubewalk_warnings', so these win.
function(tubewalk_test_opt_flags)
  if(NOT TUBEWALK_TEST_OPT_FLAGS)
    return()
  endif()
  separate_arguments(_opt UNIX_COMMAND "${TUBEWALK_TEST_OPT_FLAGS}")
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    list(APPEND _opt -Wno-maybe-uninitialized -Wno-null-dereference)
  endif()
  set_property(SOURCE ${ARGN} APPEND PROPERTY COMPILE_OPTIONS ${_opt})
endfunction()

# tubewalk_add_test(NAME [KEEP_OPT] SOURCES ... LIBS ... LABELS ...): a GoogleTest executable
# registered with ctest through gtest_discover_tests; LABELS are ctest labels (quick, slow, module
# names). TUBEWALK_TEST_OPT_FLAGS (CI presets: -O1 in Release, -O0 in the sanitizer tree) compile
# the test's own sources cheaper; the code under test is in the libraries, built with the build
# type's flags. KEEP_OPT: the test spends its time in its own sources (decision 146).
function(tubewalk_add_test name)
  cmake_parse_arguments(ARG "KEEP_OPT" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} tubewalk_test_support GTest::gtest_main
                        tubewalk_warnings)
  if(NOT ARG_KEEP_OPT)
    tubewalk_test_opt_flags(${ARG_SOURCES})
  endif()
  # gtest_discover_tests (CMake 3.25, post-build discovery) flattens a list-valued property, so
  # only the first label would stick. ctest -L/-LE take regular expressions: one joined label
  # such as "design-slow" is selected by `-L design`, `-L slow` and excluded by `-LE slow`.
  string(REPLACE ";" "-" labels "${ARG_LABELS}")
  gtest_discover_tests(${name} PROPERTIES LABELS "${labels}"
                       DISCOVERY_TIMEOUT 60 WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  # CI's ASan stage (scripts/asan-ci.sh ci, ctest preset asan-ci) runs no slow suite, so it builds
  # the target tubewalk_ci_build (the CLI and these executables) instead of all (decision 119).
  if(NOT labels MATCHES "slow")
    set_property(GLOBAL APPEND PROPERTY TUBEWALK_CI_TEST_TARGETS ${name})
  endif()
endfunction()
