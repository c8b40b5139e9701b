# cmake -P script of the packaging test (see CMakeLists.txt): install, configure, build, run.
foreach(v BUILD_DIR CONSUMER_SOURCE WORK_DIR CXX_COMPILER PROBLEM)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "run_packaging.cmake: ${v} is not set")
  endif()
endforeach()

function(run_step what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "packaging: ${what} failed (${rc}):\n${out}\n${err}")
  endif()
  set(step_output "${out}" PARENT_SCOPE)
endfunction()

set(prefix ${WORK_DIR}/prefix)
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})

run_step("cmake --install" ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})
if(NOT EXISTS ${prefix}/lib/cmake/tubewalk/tubewalkConfig.cmake AND NOT EXISTS ${prefix}/lib64/cmake/tubewalk/tubewalkConfig.cmake)
  file(GLOB_RECURSE cfg ${prefix}/*tubewalkConfig.cmake)
  if(NOT cfg)
    message(FATAL_ERROR "packaging: no tubewalkConfig.cmake under ${prefix}")
  endif()
endif()

run_step("configure consumer" ${CMAKE_COMMAND} -S ${CONSUMER_SOURCE} -B ${WORK_DIR}/build
         -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_CXX_COMPILER=${CXX_COMPILER}
         "-DCMAKE_CXX_FLAGS=${EXTRA_FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${EXTRA_FLAGS}")
run_step("build consumer" ${CMAKE_COMMAND} --build ${WORK_DIR}/build)
run_step("run consumer" ${WORK_DIR}/build/tubewalk_consumer ${PROBLEM})
message(STATUS "${step_output}")
if(NOT step_output MATCHES "nodes 3 edges 7")
  message(FATAL_ERROR "packaging: unexpected consumer output:\n${step_output}")
endif()
