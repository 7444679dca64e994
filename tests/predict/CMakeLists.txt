# utrench-predict's core and the skymask of tools/sim's geometry library.
if(NOT TARGET urbantrench_predict)
  return()
endif()
ut_add_gtest(predict_test predict_test.cpp skymask_test.cpp range_error_test.cpp LIBS urbantrench_predict SQLite::SQLite3 Eigen3::Eigen)
