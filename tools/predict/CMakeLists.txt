# utrench-predict: trench-model predictions over a map and a time window (counts, DOP,
# HPL/UTPL), as GeoPackage layers, a per-epoch table and PNG maps; and the comparison of
# the trench's LOS calls with skymasks ray-cast against the footprints (tools/sim's
# geometry library, linked, not copied).
# tools/report and tools/sim come later in the folder order; they are always built with
# the tools, so only the optional parts are tested here.
if(TARGET urbantrench_gnss AND TARGET urbantrench_extract)
  find_package(GDAL CONFIG QUIET)
  if(NOT GDAL_FOUND)
    find_package(GDAL REQUIRED)
  endif()
  add_library(urbantrench_predict STATIC src/predict.cpp src/sky.cpp src/stations.cpp src/run.cpp src/outputs.cpp)
  target_include_directories(urbantrench_predict PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(urbantrench_predict PUBLIC urbantrench_sdk urbantrench_gnss urbantrench_sim_geom utrench_report
                        Eigen3::Eigen Threads::Threads PRIVATE GDAL::GDAL)
  target_compile_features(urbantrench_predict PUBLIC cxx_std_17)
  ut_project_warnings(urbantrench_predict)

  add_executable(utrench-predict src/main.cpp)
  target_link_libraries(utrench-predict PRIVATE urbantrench_predict)
  ut_project_warnings(utrench-predict)
  install(TARGETS utrench-predict RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

  add_executable(utrench-skymask src/skymask_main.cpp)
  target_link_libraries(utrench-skymask PRIVATE urbantrench_predict urbantrench_extract)
  ut_project_warnings(utrench-skymask)
  install(TARGETS utrench-skymask RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
