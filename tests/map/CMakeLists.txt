ut_add_gtest(ut_map_test map_open_test.cpp map_match_test.cpp map_bruteforce_test.cpp LIBS SQLite::SQLite3 Eigen3::Eigen)
# Its own program: it replaces the global operator new to count allocations.
ut_add_gtest(ut_map_alloc_test map_alloc_test.cpp LIBS SQLite::SQLite3 Eigen3::Eigen)
# Optional: opens a map made by the extractor from the real data (skips without either).
if(TARGET utrench-extract)
  ut_add_gtest(ut_map_extracted_test map_extracted_test.cpp LIBS SQLite::SQLite3 Eigen3::Eigen)
  add_dependencies(ut_map_extracted_test utrench-extract)
  target_compile_definitions(ut_map_extracted_test PRIVATE UT_EXTRACT_EXE="$<TARGET_FILE:utrench-extract>")
endif()
