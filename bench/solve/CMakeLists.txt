ut_add_benchmark(ut_solve_bench solve_bench.cpp LIBS Eigen3::Eigen)
