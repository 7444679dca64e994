# Needs utrench-report, which UT_BUILD_TOOLS / UT_BUILD_EXTRACT may leave out.
if(NOT TARGET utrench-report)
  return()
endif()

# Tests of tools/report: Stanford regions and figures, the report's numbers, the confusion matrix.
if(TARGET utrench_report)
  if(TARGET utrench_rtkpos)
    ut_add_gtest(rtkpos_test SOURCES rtkpos_test.cpp LIBS utrench_rtkpos)
    add_test(NAME report_cli_rtkpos_missing_input
             COMMAND utrench-rtkpos --pos does-not-exist.pos -o ${CMAKE_CURRENT_BINARY_DIR}/never.csv)
    set_tests_properties(report_cli_rtkpos_missing_input PROPERTIES WILL_FAIL TRUE)
  endif()
  ut_add_gtest(report_test SOURCES stanford_test.cpp report_test.cpp cdf_test.cpp test_files.cpp LIBS utrench_report)

  # The CLIs must refuse bad input with a message and a non-zero exit, never crash.
  add_test(NAME report_cli_stanford_missing_input
           COMMAND utrench-stanford --pairs does-not-exist.csv -o ${CMAKE_CURRENT_BINARY_DIR}/never)
  add_test(NAME report_cli_stanford_unknown_component
           COMMAND utrench-stanford --epochs x.csv --mode standard --component sideways -o ${CMAKE_CURRENT_BINARY_DIR}/never)
  add_test(NAME report_cli_report_missing_replay
           COMMAND utrench-report --replay does-not-exist -o ${CMAKE_CURRENT_BINARY_DIR}/never_report)
  set_tests_properties(report_cli_stanford_missing_input report_cli_stanford_unknown_component
                       report_cli_report_missing_replay PROPERTIES WILL_FAIL TRUE)
endif()
