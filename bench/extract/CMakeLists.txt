# Extraction throughput on the Monaco extract (23k buildings): casting with 1 and 2 threads.
if(NOT TARGET urbantrench_extract)
  return()
endif()
ut_add_benchmark(extract_bench SOURCES extract_bench.cpp LIBS urbantrench_extract)
