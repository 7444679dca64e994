# utrench-replay: real RINEX drives through the SDK solver, in every mode, with the
# CSV/GeoJSON/KML outputs of tools/README.md.
add_library(urbantrench_replay STATIC src/replay.cpp src/outputs.cpp src/stats.cpp src/street_tracker.cpp)
target_include_directories(urbantrench_replay PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(urbantrench_replay PUBLIC urbantrench_gnss urbantrench_sdk urbantrench_core_internal urbantrench_safeio)
target_compile_features(urbantrench_replay PUBLIC cxx_std_17)
ut_project_warnings(urbantrench_replay)

add_executable(utrench-replay src/main.cpp)
target_link_libraries(utrench-replay PRIVATE urbantrench_replay)
ut_project_warnings(utrench-replay)
install(TARGETS utrench-replay RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
