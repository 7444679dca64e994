# Needs utrench-report, which UT_BUILD_TOOLS / UT_BUILD_EXTRACT may leave out.
if(NOT TARGET utrench-report)
  return()
endif()

# Tests of tools/report: Stanford regions and figures, the report's numbers, the confusion matrix.
include(${PROJECT_SOURCE_DIR}/tests/common/cli_failure.cmake)
if(TARGET utrench_report)
  if(TARGET utrench_rtkpos)
    ut_add_gtest(rtkpos_test SOURCES rtkpos_test.cpp LIBS utrench_rtkpos)
    ut_add_cli_failure_test(report_cli_rtkpos_missing_input "does-not-exist[.]pos"
      $<TARGET_FILE:utrench-rtkpos> --pos does-not-exist.pos -o ${CMAKE_CURRENT_BINARY_DIR}/never.csv)
  endif()
  ut_add_gtest(report_test SOURCES stanford_test.cpp report_test.cpp cdf_test.cpp test_files.cpp LIBS utrench_report)

  # The CLIs must refuse bad input with their own message and a non-zero exit, never crash.
  # The component test reads a real epochs file, so that only the component can be refused.
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/cli_epochs.csv
       "gps_week,tow_s,mode,status,err_h_m,err_u_m,err_3d_m,hpl_m,vpl_m,utpl_3d_m,utpl_h_m,utpl_v_m\n"
       "1900,100,standard,ok,3,4,5,10,12,15,11,13\n")
  ut_add_cli_failure_test(report_cli_stanford_missing_input "does-not-exist[.]csv"
    $<TARGET_FILE:utrench-stanford> --pairs does-not-exist.csv -o ${CMAKE_CURRENT_BINARY_DIR}/never)
  ut_add_cli_failure_test(report_cli_stanford_unknown_component "unknown --component 'sideways'"
    $<TARGET_FILE:utrench-stanford> --epochs ${CMAKE_CURRENT_BINARY_DIR}/cli_epochs.csv --mode standard
    --component sideways -o ${CMAKE_CURRENT_BINARY_DIR}/never)
  ut_add_cli_failure_test(report_cli_report_missing_replay "does-not-exist"
    $<TARGET_FILE:utrench-report> --replay does-not-exist -o ${CMAKE_CURRENT_BINARY_DIR}/never_report)
  # The same file with a valid component is accepted: the refusal above is the component's.
  add_test(NAME report_cli_stanford_valid_component
           COMMAND utrench-stanford --epochs ${CMAKE_CURRENT_BINARY_DIR}/cli_epochs.csv --mode standard
                   --component horizontal -o ${CMAKE_CURRENT_BINARY_DIR}/cli_stanford)
endif()

# The CSV readers' fuzzer (CsvTable, load_epochs; tests/fuzz, built with clang++ from the
# reader sources); a short run is a test, `make fuzz` a long one.
if(UT_FUZZ_REPORT)
  file(COPY ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_seeds/csv DESTINATION ${CMAKE_CURRENT_BINARY_DIR}/fuzz_corpus)
  add_test(NAME report_fuzz_csv
    COMMAND ${UT_FUZZ_BINARY_DIR}/fuzz_report_csv -runs=20000 -max_total_time=8 -timeout=10 -rss_limit_mb=2048
            -max_len=4096 ${CMAKE_CURRENT_BINARY_DIR}/fuzz_corpus/csv)
endif()
