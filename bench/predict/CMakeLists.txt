if(TARGET urbantrench_predict)
  ut_add_benchmark(bench_predict predict_bench.cpp LIBS urbantrench_predict)
endif()
