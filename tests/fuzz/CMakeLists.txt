# The libFuzzer programs, a project of their own built with clang++ (libFuzzer exists only in
# clang) whatever compiler builds the rest: tests/CMakeLists.txt builds it as an external
# project with CMAKE_CXX_COMPILER=clang++ in tests/fuzz of the build tree, and the test
# folders register the short runs as tests (gnss_fuzz_*, map_fuzz_*, extract_fuzz_attributes,
# report_fuzz_csv). Ordinary targets, so that CMake tracks their headers itself. Every
# program is built with AddressSanitizer and UBSan at -O1, from the sources it fuzzes.
#
#   UT_FUZZ_GNSS     the RINEX obs/nav, truth and SP3 readers (tools/gnss)
#   UT_FUZZ_MAP      the SDK's GeoPackage reader: geometry blobs and whole map files
#   UT_FUZZ_EXTRACT  the extractor's attribute parsers
#   UT_FUZZ_REPORT   the report's CSV readers
cmake_minimum_required(VERSION 3.16)
if(POLICY CMP0128)
  cmake_policy(SET CMP0128 NEW)  # -std=c++17, not clang's gnu++ default (as the top CMakeLists.txt)
endif()
project(UrbanTrenchFuzz LANGUAGES CXX)
set(CMAKE_CXX_EXTENSIONS OFF)
get_filename_component(UT_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)

option(UT_FUZZ_GNSS "Fuzz the GNSS file readers" ON)
option(UT_FUZZ_MAP "Fuzz the SDK's GeoPackage reader" ON)
option(UT_FUZZ_EXTRACT "Fuzz the extractor's attribute parsers" ON)
option(UT_FUZZ_REPORT "Fuzz the report's CSV readers" ON)

set(ut_fuzz_sanitize -fsanitize=address,undefined -fno-sanitize-recover=undefined)
set(ut_fuzz_compile -O1 -g -fno-omit-frame-pointer ${ut_fuzz_sanitize})

# ut_fuzz_objects(NAME SOURCES...): code under test, instrumented for the fuzzer.
function(ut_fuzz_objects name)
  add_library(${name} OBJECT ${ARGN})
  target_compile_features(${name} PUBLIC cxx_std_17)
  target_compile_options(${name} PRIVATE ${ut_fuzz_compile} -fsanitize=fuzzer-no-link)
endfunction()

# ut_fuzzer(NAME SOURCES... [LIBS ...]): a libFuzzer program, NAME in this folder of the build.
function(ut_fuzzer name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_compile_features(${name} PRIVATE cxx_std_17)
  target_compile_options(${name} PRIVATE ${ut_fuzz_compile} -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE ${ut_fuzz_sanitize} -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE ${ARG_LIBS})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
endfunction()

if(UT_FUZZ_GNSS OR UT_FUZZ_MAP)
  find_package(Eigen3 3.3 REQUIRED NO_MODULE)
endif()

if(UT_FUZZ_GNSS)
  include(${UT_ROOT}/tools/gnss/sources.cmake)
  ut_fuzz_objects(ut_fuzz_gnss_lib ${UT_GNSS_SOURCES} ${UT_ROOT}/sdk/core/geodesy.cpp)
  target_include_directories(ut_fuzz_gnss_lib PUBLIC ${UT_GNSS_INCLUDE_DIR} ${UT_ROOT}/sdk/core/include)
  target_link_libraries(ut_fuzz_gnss_lib PUBLIC Eigen3::Eigen)
  foreach(name rinex_obs rinex_nav truth sp3)
    ut_fuzzer(fuzz_${name} SOURCES ${UT_ROOT}/tests/gnss/fuzz_${name}.cpp LIBS ut_fuzz_gnss_lib)
  endforeach()
endif()

if(UT_FUZZ_MAP)
  find_package(SQLite3 REQUIRED)
  include(${UT_ROOT}/cmake/EmbedSchema.cmake)
  ut_embed_schema(${PROJECT_BINARY_DIR}/generated/map/trench_map_schema.h)
  ut_fuzz_objects(ut_fuzz_map_lib
    ${UT_ROOT}/sdk/map/gpkg_geometry.cpp ${UT_ROOT}/sdk/map/map_reader.cpp ${UT_ROOT}/sdk/map/map_arcs.cpp
    ${UT_ROOT}/sdk/map/map_index.cpp ${UT_ROOT}/sdk/core/geodesy.cpp)
  target_include_directories(ut_fuzz_map_lib PUBLIC ${UT_ROOT}/sdk ${UT_ROOT}/sdk/core/include ${UT_ROOT}/include
                             ${PROJECT_BINARY_DIR}/generated)
  target_compile_definitions(ut_fuzz_map_lib PUBLIC EIGEN_MPL2_ONLY)
  target_link_libraries(ut_fuzz_map_lib PUBLIC Eigen3::Eigen SQLite::SQLite3)
  foreach(name blob file)
    ut_fuzzer(fuzz_map_${name} SOURCES ${UT_ROOT}/tests/map/fuzz_map_${name}.cpp LIBS ut_fuzz_map_lib)
  endforeach()
endif()

if(UT_FUZZ_EXTRACT)
  ut_fuzzer(fuzz_attributes SOURCES ${UT_ROOT}/tests/extract/fuzz_attributes.cpp ${UT_ROOT}/extract/src/attributes.cpp)
  target_include_directories(fuzz_attributes PRIVATE ${UT_ROOT}/extract/include ${UT_ROOT}/extract/src)
endif()

if(UT_FUZZ_REPORT)
  ut_fuzzer(fuzz_report_csv SOURCES ${UT_ROOT}/tests/report/fuzz_report_csv.cpp
    ${UT_ROOT}/tools/report/src/table_io.cpp ${UT_ROOT}/tools/report/src/replay_data.cpp
    ${UT_ROOT}/tools/common/src/safe_output.cpp)
  target_include_directories(fuzz_report_csv PRIVATE ${UT_ROOT}/tools/report/src ${UT_ROOT}/tools/common/include)
endif()
