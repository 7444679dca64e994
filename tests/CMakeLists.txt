find_package(GTest REQUIRED)
include(GoogleTest)

# ut_add_gtest(NAME SOURCES... [LIBS libs...]): one GoogleTest program, registered with ctest.
function(ut_add_gtest name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES} ${ARG_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE urbantrench_sdk urbantrench_core_internal GTest::gtest GTest::gtest_main
                        Threads::Threads ${ARG_LIBS})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/sdk ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE UT_DATA_DIR="${UT_DATA_DIR}" UT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  ut_project_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "UT_DATA_DIR=${UT_DATA_DIR}")
endfunction()

# The fuzzers are compiled by clang through custom commands (the project's compiler is GCC);
# IMPLICIT_DEPENDS does not see headers through their -I paths, so a changed header once left
# a stale object whose struct layout no longer matched (a false crash). Every fuzz command
# therefore depends on every header of the project.
file(GLOB_RECURSE UT_FUZZ_HEADER_DEPENDS CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/include/*.h ${PROJECT_SOURCE_DIR}/sdk/*.hpp ${PROJECT_SOURCE_DIR}/tools/*.hpp
  ${PROJECT_SOURCE_DIR}/extract/*.hpp ${PROJECT_SOURCE_DIR}/tests/*.hpp)

# Each part of the project keeps its tests in a folder of its own with its own CMakeLists.txt
# (common/ holds the helpers they share). A folder whose part is not built returns early.
# UT_TEST_DIRS, when set, names the only folders to build (the ARM build: the SDK's own).
set(ut_test_dirs abi arch common_io extract gnss integrity map package predict replay report sim solve trench)
set(UT_TEST_DIRS "" CACHE STRING "Test folders to build (empty: all)")
if(UT_TEST_DIRS)
  set(ut_test_dirs ${UT_TEST_DIRS})
  list(SORT ut_test_dirs)
endif()
foreach(dir ${ut_test_dirs})
  add_subdirectory(${dir})
endforeach()
