# utrench-sim: urban pseudoranges from real buildings and a real constellation, with a
# ray-traced truth that shares nothing with the SDK's trench model.
# The ray tracer (scene, paths) is a library of its own with no GDAL and no GNSS code,
# so its tests build even when the other tools are absent.
add_library(urbantrench_sim_geom STATIC scene.cpp raytrace.cpp skymask.cpp)
target_include_directories(urbantrench_sim_geom PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(urbantrench_sim_geom PUBLIC Eigen3::Eigen)
target_compile_features(urbantrench_sim_geom PUBLIC cxx_std_17)
ut_project_warnings(urbantrench_sim_geom)

if(TARGET urbantrench_gnss AND TARGET urbantrench_extract AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/simulate.cpp")
  find_package(GDAL CONFIG QUIET)
  if(NOT GDAL_FOUND)
    find_package(GDAL REQUIRED)
  endif()
  add_library(urbantrench_sim STATIC simulate.cpp route.cpp citygen.cpp output.cpp realism.cpp)
  target_include_directories(urbantrench_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(urbantrench_sim PUBLIC urbantrench_sim_geom urbantrench_gnss urbantrench_extract
                        urbantrench_sdk urbantrench_core_internal Threads::Threads PRIVATE GDAL::GDAL)
  target_compile_features(urbantrench_sim PUBLIC cxx_std_17)
  ut_project_warnings(urbantrench_sim)
  # The tools' command line (urbantrench_tools/cli.hpp); its safe outputs are compiled into
  # urbantrench_extract, so only the headers are needed here.
  set(ut_sim_cli_include $<TARGET_PROPERTY:urbantrench_safeio,INTERFACE_INCLUDE_DIRECTORIES>)
  add_executable(utrench-sim main.cpp)
  target_link_libraries(utrench-sim PRIVATE urbantrench_sim)
  target_include_directories(utrench-sim PRIVATE ${ut_sim_cli_include})
  ut_project_warnings(utrench-sim)
  install(TARGETS utrench-sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  # The realism check's figures of one drive (real or simulated); see README.md.
  add_executable(utrench-sim-realism realism_main.cpp)
  target_link_libraries(utrench-sim-realism PRIVATE urbantrench_sim)
  target_include_directories(utrench-sim-realism PRIVATE ${ut_sim_cli_include})
  ut_project_warnings(utrench-sim-realism)
endif()
