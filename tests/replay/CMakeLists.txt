# Needs utrench-replay, which UT_BUILD_TOOLS / UT_BUILD_EXTRACT may leave out.
if(NOT TARGET utrench-replay)
  return()
endif()

# The replay CLI end to end, and against RTKLIB's rnx2rtkp (skipped when absent).
find_program(UT_RNX2RTKP_EXE rnx2rtkp)
if(NOT UT_RNX2RTKP_EXE)
  message(STATUS "rnx2rtkp not found: the RTKLIB comparison tests will skip")
  set(UT_RNX2RTKP_EXE "")
endif()

ut_add_gtest(replay_rtklib_test rtklib_compare_test.cpp LIBS urbantrench_gnss)
target_compile_definitions(replay_rtklib_test PRIVATE
  UT_REPLAY_EXE="$<TARGET_FILE:utrench-replay>" UT_RNX2RTKP="${UT_RNX2RTKP_EXE}")
add_dependencies(replay_rtklib_test utrench-replay)

ut_add_gtest(replay_output_safety_test output_safety_test.cpp)
target_compile_definitions(replay_output_safety_test PRIVATE UT_REPLAY_EXE="$<TARGET_FILE:utrench-replay>")
add_dependencies(replay_output_safety_test utrench-replay)

ut_add_gtest(replay_cli_test replay_cli_test.cpp)
target_compile_definitions(replay_cli_test PRIVATE UT_REPLAY_EXE="$<TARGET_FILE:utrench-replay>")
add_dependencies(replay_cli_test utrench-replay)
if(TARGET utrench-sim)
  target_compile_definitions(replay_rtklib_test PRIVATE UT_SIM_EXE="$<TARGET_FILE:utrench-sim>")
  add_dependencies(replay_rtklib_test utrench-sim)
endif()

# The street tracker on a test-written two-street map (no data needed).
ut_add_gtest(replay_street_tracker_test street_tracker_test.cpp LIBS urbantrench_replay SQLite::SQLite3 Eigen3::Eigen)
