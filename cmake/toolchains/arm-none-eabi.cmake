# Bare-metal 32-bit ARM (Cortex-A/R class) with Debian's gcc-arm-none-eabi, newlib
# (libnewlib-arm-none-eabi) and its C++ library (libstdc++-arm-none-eabi-newlib), for the
# SDK core in firmware/ (docs/firmware.md). scripts/install-deps installs them.
#
#   cmake -S firmware -B build/armeabi -DCMAKE_TOOLCHAIN_FILE=../cmake/toolchains/arm-none-eabi.cmake
#
# Default target: Cortex-R5F (ARMv7-R, Thumb-2, VFPv3-D16 double-precision FPU, hard-float
# ABI), as in the real-time cores next to automotive application processors; newlib's
# matching multilib is thumb/v7+fp/hard. Another core: -DUT_ARM_CPU_FLAGS="..." and
# -DUT_QEMU_CPU=... (Cortex-A9: "-mcpu=cortex-a9 -mthumb -mfpu=vfpv3-d16 -mfloat-abi=hard", cortex-a9).
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

find_program(CMAKE_C_COMPILER NAMES arm-none-eabi-gcc REQUIRED)
find_program(CMAKE_CXX_COMPILER NAMES arm-none-eabi-g++ REQUIRED)
find_program(CMAKE_SIZE NAMES arm-none-eabi-size)

set(UT_ARM_CPU_FLAGS "-mcpu=cortex-r5 -mthumb -mfpu=vfpv3-d16 -mfloat-abi=hard"
    CACHE STRING "Target CPU and floating-point ABI flags")
set(UT_QEMU_CPU cortex-r5f CACHE STRING "qemu-arm -cpu for the tests")
set(CMAKE_C_FLAGS_INIT "${UT_ARM_CPU_FLAGS}")
set(CMAKE_CXX_FLAGS_INIT "${UT_ARM_CPU_FLAGS}")
set(CMAKE_EXE_LINKER_FLAGS_INIT "${UT_ARM_CPU_FLAGS}")

# The tests are ARM semihosting programs (newlib's rdimon): qemu-arm runs them in user mode,
# their output and exit status reach the host.
find_program(UT_QEMU_ARM NAMES qemu-arm qemu-arm-static)
if(UT_QEMU_ARM)
  set(CMAKE_CROSSCOMPILING_EMULATOR ${UT_QEMU_ARM} -cpu ${UT_QEMU_CPU})
endif()

# Headers and libraries are the toolchain's own; of the host only Eigen's (header-only) folder.
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
