# Cross-build for 64-bit ARM Linux with Debian's cross compiler and multiarch libraries:
#   gcc-aarch64-linux-gnu g++-aarch64-linux-gnu      (compilers, libc and libstdc++ for arm64)
#   libsqlite3-dev:arm64 libgtest-dev:arm64           (after `dpkg --add-architecture arm64`)
#   qemu-user                                         (qemu-aarch64, runs the tests)
# scripts/install-deps installs all of them. Headers that are the same on every
# architecture (Eigen, Boost, sqlite3.h, gtest) come from /usr/include; libraries from
# /usr/lib/aarch64-linux-gnu (CMAKE_LIBRARY_ARCHITECTURE), never the host's.
#
#   cmake -S . -B build/arm64 -DCMAKE_TOOLCHAIN_FILE=cmake/toolchains/aarch64-linux-gnu.cmake
#
# Tests run under qemu-user through CMAKE_CROSSCOMPILING_EMULATOR, so ctest works as on the host.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(UT_CROSS_TRIPLET aarch64-linux-gnu)
set(CMAKE_LIBRARY_ARCHITECTURE ${UT_CROSS_TRIPLET})

find_program(CMAKE_C_COMPILER NAMES ${UT_CROSS_TRIPLET}-gcc REQUIRED)
find_program(CMAKE_CXX_COMPILER NAMES ${UT_CROSS_TRIPLET}-g++ REQUIRED)

# The target's loader and libraries as Debian's cross packages lay them out.
set(UT_CROSS_SYSROOT /usr/${UT_CROSS_TRIPLET} CACHE PATH "Where qemu-user finds the target's loader and libraries")
find_program(UT_QEMU_AARCH64 NAMES qemu-aarch64 qemu-aarch64-static)
if(UT_QEMU_AARCH64)
  set(CMAKE_CROSSCOMPILING_EMULATOR ${UT_QEMU_AARCH64} -L ${UT_CROSS_SYSROOT})
endif()

# Floating-point contraction: GCC contracts a*b+c into one fused multiply-add by default
# for C++ (-ffp-contract=fast), which aarch64 has and baseline x86-64 does not, so the
# same source rounds differently on the two. Off by default here, so the aarch64 build
# computes what the x86-64 build computes (docs/firmware.md: what differs either way).
set(UT_FP_CONTRACT off CACHE STRING "-ffp-contract= for the aarch64 build (off or fast)")
set(CMAKE_C_FLAGS_INIT "-ffp-contract=${UT_FP_CONTRACT}")
set(CMAKE_CXX_FLAGS_INIT "-ffp-contract=${UT_FP_CONTRACT}")

# Programs (found with find_program) are the host's; libraries and packages the target's.
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)

# Programs are linked statically (Debian ships libgtest.a, libsqlite3.a and glibc's libc.a
# for arm64): under Debian 12's qemu-user 7.2 a dynamically linked guest that calls fork()
# hangs in the child (a static one does not), and the tests that prove a call cannot block
# run it in a forked child. Static programs also start faster under emulation.
option(UT_CROSS_STATIC "Link the aarch64 programs statically" ON)
if(UT_CROSS_STATIC)
  # The allocation tests replace malloc/calloc/realloc and call glibc's __libc_malloc: in a
  # static link glibc's malloc.o comes along and defines them too. The program's own
  # definitions come first and win, as they would by interposition in a dynamic link.
  set(CMAKE_EXE_LINKER_FLAGS_INIT "-static -Wl,--allow-multiple-definition")
  # FindSQLite3 would take the shared object; the archive of the same package instead.
  set(SQLite3_LIBRARY /usr/lib/${UT_CROSS_TRIPLET}/libsqlite3.a CACHE FILEPATH "SQLite for the static aarch64 programs")
endif()
