ut_add_benchmark(ut_map_bench map_bench.cpp LIBS SQLite::SQLite3)
