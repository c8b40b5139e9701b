# CMake toolchain file: arm-none-eabi GCC (Debian gcc-arm-none-eabi + libnewlib-arm-none-eabi) for
# the CrazyFlie's STM32F405 (Cortex-M4F, single-precision FPU, hard-float ABI). Used by firmware/
# (docs/onboard.md). Bare metal: no OS, try-compiles build static libraries (no startup to link).
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)
set(TUBEWALK_CORTEX_M4F_FLAGS "-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard")
set(CMAKE_C_FLAGS_INIT "${TUBEWALK_CORTEX_M4F_FLAGS}")
set(CMAKE_CXX_FLAGS_INIT "${TUBEWALK_CORTEX_M4F_FLAGS}")
set(CMAKE_ASM_FLAGS_INIT "${TUBEWALK_CORTEX_M4F_FLAGS}")
set(CMAKE_EXE_LINKER_FLAGS_INIT "${TUBEWALK_CORTEX_M4F_FLAGS}")
# Headers and libraries of the target come from the toolchain; programs (size, objcopy) from the host.
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
