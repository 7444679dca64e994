# The two commands of the README. Both install what is missing first.
#   make demo   build (Release) and run the main job
#   make test   build with ASan + UBSan and run the whole test suite
UT_DATA_DIR ?= ../shared/data
export UT_DATA_DIR
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
CMAKE_COMMON = -DUT_DATA_DIR=$(abspath $(UT_DATA_DIR))

.PHONY: deps demo test build-release build-test clean fuzz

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

test: build-test
	cd build/test && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	  ctest --output-on-failure -j $(JOBS) --timeout 900

# Longer fuzzing than make test's short runs: every fuzz test FUZZ_REPEAT times in a row,
# each run starting from the corpus the previous ones grew in the build tree (minutes).
FUZZ_REPEAT ?= 20
fuzz: build-test
	cd build/test && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	  ctest --output-on-failure -R fuzz --repeat until-fail:$(FUZZ_REPEAT) --timeout 900

clean:
	rm -rf build
