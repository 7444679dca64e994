# Short programs that show an integrator how to call the SDK; the tests run them.
add_executable(ut_sky_table sky_table.c)
target_link_libraries(ut_sky_table PRIVATE urbantrench_sdk m)
ut_project_warnings(ut_sky_table)
if(UT_BUILD_TESTS)
  add_test(NAME examples.sky_table COMMAND ut_sky_table)
endif()

# The solver's epoch loop, from C and from C++.
add_executable(ut_epoch_loop epoch_loop.c)
target_link_libraries(ut_epoch_loop PRIVATE urbantrench_sdk m)
ut_project_warnings(ut_epoch_loop)
add_executable(ut_epoch_loop_cpp epoch_loop.cpp)
target_link_libraries(ut_epoch_loop_cpp PRIVATE urbantrench_sdk)
ut_project_warnings(ut_epoch_loop_cpp)
if(UT_BUILD_TESTS)
  add_test(NAME examples.epoch_loop COMMAND ut_epoch_loop)
  add_test(NAME examples.epoch_loop_cpp COMMAND ut_epoch_loop_cpp)
endif()
