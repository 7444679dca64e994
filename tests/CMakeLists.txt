find_package(GTest REQUIRED)
include(GoogleTest)

# ut_add_gtest(NAME SOURCES... [LIBS libs...]): one GoogleTest program, registered with ctest.
function(ut_add_gtest name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES} ${ARG_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE urbantrench_sdk urbantrench_core_internal GTest::gtest GTest::gtest_main
                        Threads::Threads ${ARG_LIBS})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/sdk ${PROJECT_SOURCE_DIR}/sdk/map/include
                             ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE UT_DATA_DIR="${UT_DATA_DIR}" UT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_compile_features(${name} PRIVATE cxx_std_17)
  ut_project_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "UT_DATA_DIR=${UT_DATA_DIR}")
endfunction()

# Each part of the project keeps its tests in a folder of its own with its own CMakeLists.txt
# (common/ holds the helpers they share). A folder whose part is not built returns early.
# UT_TEST_DIRS, when set, names the only folders to build (the ARM build: the SDK's own).
set(ut_test_dirs abi arch common_io extract gnss integrity map package predict replay report sim solve trench)
set(UT_TEST_DIRS "" CACHE STRING "Test folders to build (empty: all)")
if(UT_TEST_DIRS)
  set(ut_test_dirs ${UT_TEST_DIRS})
  list(SORT ut_test_dirs)
endif()
# The libFuzzer programs: tests/fuzz, a project of its own built with clang++ whatever the
# compiler of this build (libFuzzer is clang's), as an external project in tests/fuzz of the
# build tree. Its targets are ordinary ones, so its own build tracks their headers; it is
# built with every build (BUILD_ALWAYS: a no-op when nothing changed). The test folders
# register the short runs (UT_FUZZ_BINARY_DIR/fuzz_*). Host programs: not in a cross build.
find_program(UT_CLANGXX NAMES clang++ clang++-14)
set(UT_FUZZ_BINARY_DIR ${CMAKE_CURRENT_BINARY_DIR}/fuzz)
set(UT_FUZZ_GNSS OFF)
set(UT_FUZZ_MAP OFF)
set(UT_FUZZ_EXTRACT OFF)
set(UT_FUZZ_REPORT OFF)
if(UT_CLANGXX AND NOT CMAKE_CROSSCOMPILING)
  if("gnss" IN_LIST ut_test_dirs AND TARGET urbantrench_gnss)
    set(UT_FUZZ_GNSS ON)
  endif()
  if("map" IN_LIST ut_test_dirs)
    set(UT_FUZZ_MAP ON)
  endif()
  if("extract" IN_LIST ut_test_dirs AND TARGET urbantrench_extract)
    set(UT_FUZZ_EXTRACT ON)
  endif()
  if("report" IN_LIST ut_test_dirs AND TARGET utrench_report)
    set(UT_FUZZ_REPORT ON)
  endif()
endif()
if(UT_FUZZ_GNSS OR UT_FUZZ_MAP OR UT_FUZZ_EXTRACT OR UT_FUZZ_REPORT)
  include(ExternalProject)
  ExternalProject_Add(ut_fuzzers
    SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/fuzz
    BINARY_DIR ${UT_FUZZ_BINARY_DIR}
    CMAKE_ARGS -DCMAKE_CXX_COMPILER=${UT_CLANGXX} -DEigen3_DIR=${Eigen3_DIR}
               -DSQLite3_INCLUDE_DIR=${SQLite3_INCLUDE_DIR} -DSQLite3_LIBRARY=${SQLite3_LIBRARY}
               -DUT_FUZZ_GNSS=${UT_FUZZ_GNSS} -DUT_FUZZ_MAP=${UT_FUZZ_MAP}
               -DUT_FUZZ_EXTRACT=${UT_FUZZ_EXTRACT} -DUT_FUZZ_REPORT=${UT_FUZZ_REPORT}
    INSTALL_COMMAND ""
    BUILD_ALWAYS ON)
elseif(NOT UT_CLANGXX AND NOT CMAKE_CROSSCOMPILING)
  message(STATUS "clang++ not found: the fuzz targets are not built")
endif()

foreach(dir ${ut_test_dirs})
  add_subdirectory(${dir})
endforeach()
