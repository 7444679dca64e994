# Needs urbantrench_safeio, built with the extractor or the tools.
if(NOT TARGET urbantrench_safeio)
  return()
endif()
ut_add_gtest(common_io_test safe_output_test.cpp LIBS urbantrench_safeio)
