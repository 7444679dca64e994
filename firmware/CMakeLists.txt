# The SDK core for bare-metal firmware: trench geometry, solver, integrity, evidence, and the
# map's index and queries fed by ut_map_from_arcs(_in) or ut_map_from_blob(_in); no SQLite, no
# GeoPackage reader.
# Built with -fno-exceptions -fno-rtti; with ut_solver_create_in() and ut_map_from_arcs_in()
# nothing allocates at all (solve_epoch_test.cpp and map_epoch_test.cpp check it).
#
#   cmake -S firmware -B build/armeabi -DCMAKE_TOOLCHAIN_FILE=../cmake/toolchains/arm-none-eabi.cmake
#   cmake --build build/armeabi -j2 && (cd build/armeabi && ctest --output-on-failure)
#
# docs/firmware.md: the target, sizes, stack, and what is left.
cmake_minimum_required(VERSION 3.16)
# As in the host build: C++17 is asked for by each target (target_compile_features) and
# extensions are off, so the compiler gets -std=c++17, not its default gnu++17 (CMP0128 NEW:
# the standard flag is added whenever the extensions setting differs from the compiler's
# default, even where the default standard already satisfies cxx_std_17).
if(POLICY CMP0128)
  cmake_policy(SET CMP0128 NEW)
endif()
project(UrbanTrenchFirmware LANGUAGES C CXX)

set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG")
set(CMAKE_C_FLAGS_RELEASE "-O2 -DNDEBUG")

get_filename_component(UT_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/.." ABSOLUTE)
include(${UT_ROOT}/cmake/UtWarnings.cmake)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

# arm-none-eabi sizes enums to their values (-fshort-enums is its default), which would change
# the layout of every struct with an enum field and fail the solver's check that C enums are
# int-sized. ut.h gives every enum at the API a fixed-width integer type (ut_status is an
# int32_t), so the target's default is harmless; a ut.h without those types is built with
# int-sized enums instead (the linker then warns that newlib's objects use the other size: no
# enum crosses between them).
file(STRINGS "${UT_ROOT}/include/urbantrench/ut.h" ut_fixed_width_enums REGEX "^typedef int32_t ut_status;")
if(NOT ut_fixed_width_enums)
  message(STATUS "ut.h has enum-typed fields: building with -fno-short-enums")
  add_compile_options(-fno-short-enums)
endif()

# The core: the SDK's sources without SQLite (sdk/sources.cmake): core, trench, solve,
# integrity, evidence, and of sdk/map the C API of arcs and queries, the UTB blob's reader
# (ut_map_from_blob*), the per-arc checks, the index and the openings (not map_open.cpp,
# map_reader.cpp, gpkg_geometry.cpp: the GeoPackage reader; nor map_blob_write.cpp, the host's
# blob writer).
include(${UT_ROOT}/sdk/sources.cmake)
# The map's layout version, from schema/trench_map.sql as the host SDK gets it.
include(${UT_ROOT}/cmake/EmbedSchema.cmake)
ut_embed_schema(${PROJECT_BINARY_DIR}/generated/map/trench_map_schema.h)
add_library(urbantrench_core STATIC ${UT_SDK_NO_SQLITE_SOURCES})
target_compile_features(urbantrench_core PRIVATE cxx_std_17)
target_include_directories(urbantrench_core PUBLIC ${UT_ROOT}/include PRIVATE ${UT_SDK_PRIVATE_INCLUDE_DIRS}
  ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(urbantrench_core PRIVATE Eigen3::Eigen)
target_compile_definitions(urbantrench_core PRIVATE EIGEN_MPL2_ONLY)
set(UT_FIRMWARE_CXX_FLAGS -fno-exceptions -fno-rtti -fno-threadsafe-statics -ffunction-sections -fdata-sections)
target_compile_options(urbantrench_core PRIVATE ${UT_FIRMWARE_CXX_FLAGS} -fstack-usage
  "SHELL:-include ${CMAKE_CURRENT_SOURCE_DIR}/no_exceptions.hpp")
ut_project_warnings(urbantrench_core)

# One epoch, solved on the target: the noise-free synthetic scene of tests/solve (truth
# known), run under qemu-arm as a semihosting program (newlib's rdimon).
add_executable(solve_epoch_test solve_epoch_test.cpp test_support.cpp)
target_include_directories(solve_epoch_test PRIVATE ${UT_ROOT}/tests ${UT_SDK_PRIVATE_INCLUDE_DIRS})
target_link_libraries(solve_epoch_test PRIVATE urbantrench_core Eigen3::Eigen m)
target_compile_features(solve_epoch_test PRIVATE cxx_std_17)
target_compile_options(solve_epoch_test PRIVATE ${UT_FIRMWARE_CXX_FLAGS})
target_link_options(solve_epoch_test PRIVATE --specs=rdimon.specs -Wl,--gc-sections
  -Wl,--wrap=malloc -Wl,--wrap=calloc -Wl,--wrap=realloc -Wl,-Map=solve_epoch_test.map)
add_test(NAME firmware.solve_one_epoch COMMAND solve_epoch_test)
set_tests_properties(firmware.solve_one_epoch PROPERTIES TIMEOUT 300)

# A map on the target: a hand-built street of known widths and heights from arcs in a static
# arena (ut_map_from_arcs_in), a rough fix matched on it, the synthetic epoch solved with it.
add_executable(map_epoch_test map_epoch_test.cpp test_support.cpp)
target_include_directories(map_epoch_test PRIVATE ${UT_ROOT}/tests ${UT_SDK_PRIVATE_INCLUDE_DIRS})
target_link_libraries(map_epoch_test PRIVATE urbantrench_core Eigen3::Eigen m)
target_compile_features(map_epoch_test PRIVATE cxx_std_17)
target_compile_options(map_epoch_test PRIVATE ${UT_FIRMWARE_CXX_FLAGS})
target_link_options(map_epoch_test PRIVATE --specs=rdimon.specs -Wl,--gc-sections
  -Wl,--wrap=malloc -Wl,--wrap=calloc -Wl,--wrap=realloc)
add_test(NAME firmware.map_one_epoch COMMAND map_epoch_test)
set_tests_properties(firmware.map_one_epoch PROPERTIES TIMEOUT 300)

# A map from a UTB blob compiled into the program (street_blob.inc, written on the host by
# tests/map/map_blob_firmware_test.cpp): loaded into a static arena (ut_map_from_blob_in),
# matched, the synthetic epoch solved with it.
add_executable(blob_epoch_test blob_epoch_test.cpp test_support.cpp)
target_include_directories(blob_epoch_test PRIVATE ${UT_ROOT}/tests ${UT_SDK_PRIVATE_INCLUDE_DIRS})
target_link_libraries(blob_epoch_test PRIVATE urbantrench_core Eigen3::Eigen m)
target_compile_options(blob_epoch_test PRIVATE ${UT_FIRMWARE_CXX_FLAGS})
target_link_options(blob_epoch_test PRIVATE --specs=rdimon.specs -Wl,--gc-sections
  -Wl,--wrap=malloc -Wl,--wrap=calloc -Wl,--wrap=realloc)
add_test(NAME firmware.blob_one_epoch COMMAND blob_epoch_test)
set_tests_properties(firmware.blob_one_epoch PROPERTIES TIMEOUT 300)

# The smallest program that solves: what the core adds to a firmware image (--gc-sections
# keeps only what ut_solve reaches), against the same program without the SDK calls.
foreach(variant size_probe size_baseline)
  add_executable(${variant} size_probe.cpp)
  target_link_libraries(${variant} PRIVATE urbantrench_core m)
  target_compile_features(${variant} PRIVATE cxx_std_17)
  target_compile_options(${variant} PRIVATE ${UT_FIRMWARE_CXX_FLAGS})
  target_link_options(${variant} PRIVATE --specs=nosys.specs --specs=nano.specs -Wl,--gc-sections
    -Wl,-Map=${variant}.map)
endforeach()
target_compile_definitions(size_probe PRIVATE UT_SIZE_PROBE_SOLVE=1)
if(CMAKE_SIZE)
  add_custom_target(firmware_size ALL
    COMMAND ${CMAKE_SIZE} -t $<TARGET_FILE:urbantrench_core>
    COMMAND ${CMAKE_SIZE} $<TARGET_FILE:size_baseline> $<TARGET_FILE:size_probe>
    DEPENDS urbantrench_core size_probe size_baseline VERBATIM)
endif()
enable_testing()
