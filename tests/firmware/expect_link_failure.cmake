# ctest step: building TARGET in the configured firmware build BUILD_DIR must fail at the link with
# an undefined reference to __wrap_malloc (the no-heap guard of firmware/CMakeLists.txt).
execute_process(COMMAND ${CMAKE_COMMAND} --build ${BUILD_DIR} --target ${TARGET} RESULT_VARIABLE rc
                OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc EQUAL 0)
  message(FATAL_ERROR "${TARGET} linked although it calls malloc: the no-heap guard does not work")
endif()
if(NOT "${out}${err}" MATCHES "undefined reference to `__wrap_malloc'")
  message(FATAL_ERROR "${TARGET} failed, but not with the no-heap guard's error:\n${out}${err}")
endif()
message(STATUS "${TARGET}: link refused (undefined reference to __wrap_malloc), as it must")
