# The two commands of the README. Both install what is missing first.
#   make demo   build (Release) and run the main job
#   make test   build with ASan + UBSan and run the whole test suite, then make test-arm
#   make test-arm   the SDK on ARM only (docs/firmware.md)
UT_DATA_DIR ?= ../shared/data
export UT_DATA_DIR
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
CMAKE_COMMON = -DUT_DATA_DIR=$(abspath $(UT_DATA_DIR))

.PHONY: deps demo test build-release build-test clean fuzz test-arm build-arm-host build-arm64 build-armeabi

deps:
	@./scripts/install-deps

build-release: deps
	cmake -S . -B build/release -DCMAKE_BUILD_TYPE=Release -DUT_BUILD_TESTS=OFF $(CMAKE_COMMON)
	cmake --build build/release -j $(JOBS)

demo: build-release
	./scripts/demo build/release

build-test: deps
	cmake -S . -B build/test -DCMAKE_BUILD_TYPE=RelWithDebInfo -DUT_SANITIZE=ON -DUT_WERROR=ON $(CMAKE_COMMON)
	cmake --build build/test -j $(JOBS)

# Leaks inside third-party libraries the project cannot free: tests/lsan.supp says which and why.
LSAN_SUPP = LSAN_OPTIONS=suppressions=$(abspath tests/lsan.supp):print_suppressions=0

test: build-test
	cd build/test && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	  $(LSAN_SUPP) ctest --output-on-failure -j $(JOBS) --timeout 900
	$(MAKE) test-arm ARM_HOST_DUMP=build/test/tests/arch/ut_arch_dump

# make test-arm (docs/firmware.md): the SDK and its own tests (trench, map, solve, integrity,
# evidence, and the x86-64/aarch64 comparison) cross-built for aarch64 Linux, Release -O2
# without sanitizers, run under qemu-user; then the SDK core for bare-metal Cortex-R5F
# (arm-none-eabi, no exceptions, no RTTI), solving epochs under qemu-arm. Not the extractor
# or the tools: they need GDAL, Cairo and the rest for arm64.
# ARM_HOST_DUMP: an x86-64 ut_arch_dump to compare with (make test passes build/test's);
# without it, build/arm-host builds one.
ARM_CMAKE = -DCMAKE_BUILD_TYPE=Release "-DCMAKE_CXX_FLAGS_RELEASE=-O2 -DNDEBUG" "-DCMAKE_C_FLAGS_RELEASE=-O2 -DNDEBUG" \
  -DUT_BUILD_EXTRACT=OFF -DUT_BUILD_TOOLS=OFF -DUT_BUILD_EXAMPLES=OFF -DUT_BUILD_BENCHMARKS=OFF $(CMAKE_COMMON)
ARM_TEST_DIRS = trench;map;solve;integrity;arch
ifeq ($(strip $(ARM_HOST_DUMP)),)
ARM_HOST_DUMP_EXE = build/arm-host/tests/arch/ut_arch_dump
ARM_HOST_BUILD = build-arm-host
else
ARM_HOST_DUMP_EXE = $(ARM_HOST_DUMP)
ARM_HOST_BUILD =
endif

build-arm-host: deps
	cmake -S . -B build/arm-host $(ARM_CMAKE) -DUT_TEST_DIRS=arch
	cmake --build build/arm-host -j $(JOBS) --target ut_arch_dump

build-arm64: deps $(ARM_HOST_BUILD)
	cmake -S . -B build/arm64 -DCMAKE_TOOLCHAIN_FILE=$(abspath cmake/toolchains/aarch64-linux-gnu.cmake) $(ARM_CMAKE) \
	  "-DUT_TEST_DIRS=$(ARM_TEST_DIRS)" -DUT_HOST_ARCH_DUMP=$(abspath $(ARM_HOST_DUMP_EXE))
	cmake --build build/arm64 -j $(JOBS)

build-armeabi: deps
	cmake -S firmware -B build/armeabi -DCMAKE_TOOLCHAIN_FILE=$(abspath cmake/toolchains/arm-none-eabi.cmake)
	cmake --build build/armeabi -j $(JOBS)

test-arm: build-arm64 build-armeabi
	cd build/arm64 && ctest --output-on-failure -j $(JOBS) --timeout 900
	cd build/armeabi && ctest --output-on-failure --timeout 300

# Longer fuzzing than make test's short runs: every fuzz test FUZZ_REPEAT times in a row,
# each run starting from the corpus the previous ones grew in the build tree (minutes).
FUZZ_REPEAT ?= 20
fuzz: build-test
	cd build/test && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	  $(LSAN_SUPP) ctest --output-on-failure -R fuzz --repeat until-fail:$(FUZZ_REPEAT) --timeout 900

clean:
	rm -rf build
