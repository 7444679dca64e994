# ut_add_cli_failure_test(NAME REGEX COMMAND...): a test that passes when COMMAND refuses
# (exit 1..125, no signal) with a message matching REGEX (tests/common/expect_failure.cmake).
set(UT_EXPECT_FAILURE_SCRIPT ${CMAKE_CURRENT_LIST_DIR}/expect_failure.cmake)
function(ut_add_cli_failure_test name regex)
  # Quoted, the command's list stays one argument; the script splits it again.
  add_test(NAME ${name}
           COMMAND ${CMAKE_COMMAND} "-DCMD=${ARGN}" "-DREGEX=${regex}" -P ${UT_EXPECT_FAILURE_SCRIPT})
endfunction()
