# Extraction throughput on the Monaco extract (23k buildings): casting, and the whole extraction
# from the PBF and from a GeoPackage copy, with 1 and 2 threads.
if(NOT TARGET urbantrench_extract)
  return()
endif()
find_package(GDAL CONFIG QUIET)
if(NOT GDAL_FOUND)
  find_package(GDAL REQUIRED)
endif()
ut_add_benchmark(extract_bench SOURCES extract_bench.cpp LIBS urbantrench_extract GDAL::GDAL)
