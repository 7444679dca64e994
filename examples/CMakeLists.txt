# Short programs that show an integrator how to call the SDK; the tests run them.
add_executable(ut_sky_table sky_table.c)
target_link_libraries(ut_sky_table PRIVATE urbantrench_sdk m)
ut_project_warnings(ut_sky_table)
if(UT_BUILD_TESTS)
  add_test(NAME examples.sky_table COMMAND ut_sky_table)
endif()
