# Tests of the trench-map extractor (extract/). They write hand-built scenes with GDAL.
if(NOT TARGET urbantrench_extract)
  return()
endif()
find_package(GDAL CONFIG QUIET)
if(NOT GDAL_FOUND)
  find_package(GDAL REQUIRED)
endif()
ut_add_gtest(extract_test
  SOURCES scenes_test.cpp cli_inputs_test.cpp layers_test.cpp real_data_test.cpp brute_force_test.cpp
  LIBS urbantrench_extract GDAL::GDAL)
target_include_directories(extract_test PRIVATE ${PROJECT_SOURCE_DIR}/extract/src)
target_compile_definitions(extract_test PRIVATE UT_EXTRACT_EXE="$<TARGET_FILE:utrench-extract>")
add_dependencies(extract_test utrench-extract)
