# Needs utrench-sim, which UT_BUILD_TOOLS / UT_BUILD_EXTRACT may leave out.
if(NOT TARGET utrench-sim)
  return()
endif()

if(TARGET urbantrench_sim_geom)
  ut_add_gtest(sim_raytrace_test raytrace_test.cpp LIBS urbantrench_sim_geom)
endif()
if(TARGET urbantrench_sim)
  ut_add_gtest(sim_pipeline_test pipeline_test.cpp LIBS urbantrench_sim)
  ut_add_gtest(sim_receiver_test receiver_test.cpp LIBS urbantrench_sim)
  target_compile_definitions(sim_pipeline_test PRIVATE UT_SIM_EXE="$<TARGET_FILE:utrench-sim>")
  add_dependencies(sim_pipeline_test utrench-sim)
endif()
