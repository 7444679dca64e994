ut_add_gtest(ut_map_test map_open_test.cpp map_openings_test.cpp map_match_test.cpp map_bruteforce_test.cpp map_from_arcs_test.cpp map_region_test.cpp
  map_blob_test.cpp map_blob_firmware_test.cpp LIBS SQLite::SQLite3 Eigen3::Eigen)
# Its own program: it replaces the global operator new to count allocations.
ut_add_gtest(ut_map_alloc_test map_alloc_test.cpp LIBS SQLite::SQLite3 Eigen3::Eigen)
# Optional: opens a map made by the extractor from the real data (skips without either).
if(TARGET utrench-extract)
  ut_add_gtest(ut_map_extracted_test map_extracted_test.cpp LIBS SQLite::SQLite3 Eigen3::Eigen)
  add_dependencies(ut_map_extracted_test utrench-extract)
  target_compile_definitions(ut_map_extracted_test PRIVATE UT_EXTRACT_EXE="$<TARGET_FILE:utrench-extract>")
endif()

# The GeoPackage reader's fuzzers (tests/fuzz, built with clang++ on the reader's sources):
# fuzz_map_blob takes geometry blobs, fuzz_map_file whole map files. Each runs briefly as a
# test on the seeds in fuzz_seeds/ (blobs and small maps cut from a map utrench-extract made
# of the Helsinki extract), copied to the build tree.
if(UT_FUZZ_MAP)
  foreach(name blob file)
    file(COPY ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_seeds/${name} DESTINATION ${CMAKE_CURRENT_BINARY_DIR}/fuzz_corpus)
  endforeach()
  add_test(NAME map_fuzz_blob
    COMMAND ${UT_FUZZ_BINARY_DIR}/fuzz_map_blob -runs=20000 -max_total_time=8 -timeout=10
            -rss_limit_mb=2048 -max_len=4096 ${CMAKE_CURRENT_BINARY_DIR}/fuzz_corpus/blob)
  # Whole files: fewer runs, each writes and opens a small GeoPackage.
  add_test(NAME map_fuzz_file
    COMMAND ${UT_FUZZ_BINARY_DIR}/fuzz_map_file -runs=3000 -max_total_time=10 -timeout=10
            -rss_limit_mb=2048 -max_len=65536 ${CMAKE_CURRENT_BINARY_DIR}/fuzz_corpus/file)
endif()
# map_region_test keeps its 50,000-arc GeoPackage here between its tests' processes.
target_compile_definitions(ut_map_test PRIVATE UT_MAP_TEST_CACHE_DIR="${CMAKE_CURRENT_BINARY_DIR}")
