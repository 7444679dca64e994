ut_add_gtest(ut_map_test map_open_test.cpp map_match_test.cpp map_bruteforce_test.cpp LIBS SQLite::SQLite3 Eigen3::Eigen)
# Its own program: it replaces the global operator new to count allocations.
ut_add_gtest(ut_map_alloc_test map_alloc_test.cpp LIBS SQLite::SQLite3 Eigen3::Eigen)
