ut_add_benchmark(ut_map_bench map_bench.cpp LIBS SQLite::SQLite3)
# A map of a million arcs opened whole and by region (a program of its own: it replaces
# malloc to measure peak heap, and forks per measurement). The smoke test uses 4 copies.
add_executable(ut_map_region_bench map_region_bench.cpp)
target_link_libraries(ut_map_region_bench PRIVATE urbantrench_sdk urbantrench_core_internal SQLite::SQLite3 Threads::Threads)
target_include_directories(ut_map_region_bench PRIVATE ${PROJECT_SOURCE_DIR}/sdk ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(ut_map_region_bench PRIVATE UT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_features(ut_map_region_bench PRIVATE cxx_std_17)
ut_project_warnings(ut_map_region_bench)
if(UT_BUILD_TESTS)
  add_test(NAME ut_map_region_bench.smoke
    COMMAND ut_map_region_bench --copies 4 --queries 2000 --map ${CMAKE_CURRENT_BINARY_DIR}/region_smoke.gpkg)
endif()
# Loading a UTB blob (ut_map_from_blob, _in) against ut_map_open of its GeoPackage.
ut_add_benchmark(ut_map_blob_bench map_blob_bench.cpp LIBS SQLite::SQLite3)
