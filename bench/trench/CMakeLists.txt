ut_add_benchmark(bench_trench trench_bench.cpp)
