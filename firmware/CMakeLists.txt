# Firmware of the onboard step (docs/onboard.md): a standalone CMake project built from the main
# build's ctest (tests/firmware) in two configurations from the same sources and the same exported
# design (TW_EXPORT_DIR, written by `tubewalk export`):
#  - cross (-DCMAKE_TOOLCHAIN_FILE=cmake/arm-none-eabi.cmake): tw_fly.elf for the STM32F405
#    (own vector table, reset handler, linker script; newlib-nano, direct semihosting calls; no heap:
#    the link fails if anything references malloc/calloc/realloc/free);
#  - host: tw_fly_host, the same float code compiled by the host compiler.
# Both use -ffp-contract=off and no SIMD (Eigen scalar paths) so that the two evaluate the same
# IEEE single-precision operations in the same order (docs/decisions.md 87).
cmake_minimum_required(VERSION 3.22)
project(tubewalk_firmware LANGUAGES C CXX)

set(TW_EXPORT_DIR "" CACHE PATH "folder with tw_design.h / tw_design.c from `tubewalk export`")
set(TW_EIGEN_INCLUDE_DIR "/usr/include/eigen3" CACHE PATH "Eigen 3 headers")
option(TW_WERROR "warnings as errors" OFF)
if(NOT EXISTS "${TW_EXPORT_DIR}/tw_design.h" OR NOT EXISTS "${TW_EXPORT_DIR}/tw_design.c")
  message(FATAL_ERROR "TW_EXPORT_DIR=${TW_EXPORT_DIR} has no tw_design.h/tw_design.c (run `tubewalk export ... --out DIR`)")
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()
set(TW_OPTIMIZE "-O2" CACHE STRING "optimisation flag of the step and the harness (bench/firmware_figures.sh compares)")
set(_repo ${CMAKE_CURRENT_SOURCE_DIR}/..)
if(CMAKE_SYSTEM_NAME STREQUAL "Generic")
  # The CPU flags also on every target (a user's CMAKE_<LANG>_FLAGS replaces the toolchain's _INIT).
  set(_cpu -mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard)
  add_compile_options(${_cpu})
  add_link_options(${_cpu})
endif()
set(_warn -Wall -Wextra -Wshadow -Wdouble-promotion)
if(TW_WERROR)
  list(APPEND _warn -Werror)
endif()
set(_common ${TW_OPTIMIZE} -ffp-contract=off -fno-math-errno -ffunction-sections -fdata-sections)
set(_cxx -fno-exceptions -fno-rtti -fno-threadsafe-statics -fno-use-cxa-atexit)

add_library(tw_onboard STATIC ${_repo}/runtime/onboard/src/tw_step.cpp ${TW_EXPORT_DIR}/tw_design.c)
target_include_directories(tw_onboard PUBLIC ${_repo}/runtime/onboard/include ${TW_EXPORT_DIR} ${_repo}/firmware/src)
target_include_directories(tw_onboard SYSTEM PUBLIC ${TW_EIGEN_INCLUDE_DIR} ${_repo}/runtime/include)
target_compile_definitions(tw_onboard PUBLIC EIGEN_NO_MALLOC EIGEN_DONT_VECTORIZE EIGEN_NO_DEBUG)
target_compile_options(tw_onboard PRIVATE ${_warn} ${_common} $<$<COMPILE_LANGUAGE:CXX>:${_cxx}>)

if(CMAKE_SYSTEM_NAME STREQUAL "Generic")
  add_executable(tw_fly ${_repo}/firmware/src/fly_main.cpp ${_repo}/firmware/src/startup_stm32f405.c)
  set_target_properties(tw_fly PROPERTIES SUFFIX ".elf")
  target_compile_options(tw_fly PRIVATE ${_warn} ${_common} $<$<COMPILE_LANGUAGE:CXX>:${_cxx}>)
  target_link_libraries(tw_fly PRIVATE tw_onboard)
  # No heap: every allocation entry point is wrapped to a symbol nobody defines, so a reference
  # to one of them is an "undefined reference to __wrap_malloc" link error.
  set(_nomalloc)
  foreach(f malloc _malloc_r calloc _calloc_r realloc _realloc_r free _free_r memalign _memalign_r)
    string(APPEND _nomalloc ",--wrap=${f}")
  endforeach()
  target_link_options(tw_fly PRIVATE -nostartfiles --specs=nano.specs
                      -T${_repo}/firmware/stm32f405.ld -Wl,--gc-sections -Wl,-Map=tw_fly.map
                      "-Wl${_nomalloc}" -Wl,--no-warn-rwx-segments)
  # The proof that the guard works: this probe calls malloc and must not link (ctest
  # firmware.no_heap_link builds it and expects the __wrap_malloc error).
  add_executable(tw_malloc_probe EXCLUDE_FROM_ALL ${_repo}/firmware/src/malloc_probe.c ${_repo}/firmware/src/startup_stm32f405.c)
  target_include_directories(tw_malloc_probe PRIVATE ${_repo}/firmware/src)
  target_link_options(tw_malloc_probe PRIVATE -nostartfiles --specs=nano.specs -T${_repo}/firmware/stm32f405.ld
                      "-Wl${_nomalloc}" -Wl,--no-warn-rwx-segments)
  add_custom_command(TARGET tw_fly POST_BUILD COMMAND arm-none-eabi-size $<TARGET_FILE:tw_fly> > tw_fly.size
                     VERBATIM)
else()
  add_executable(tw_fly_host ${_repo}/firmware/src/fly_main.cpp)
  target_compile_options(tw_fly_host PRIVATE ${_warn} ${_common} ${_cxx})
  target_link_libraries(tw_fly_host PRIVATE tw_onboard m)
endif()
