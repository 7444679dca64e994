# urbantrench_gnss: RINEX/SP3/truth readers, broadcast orbits and atmospheric corrections
# for the offline tools (replay, simulator). Never linked into the SDK; of its internals it
# uses only the geodesy (urbantrench_core_internal).
include(${CMAKE_CURRENT_SOURCE_DIR}/sources.cmake)
add_library(urbantrench_gnss STATIC ${UT_GNSS_SOURCES})
target_include_directories(urbantrench_gnss PUBLIC ${UT_GNSS_INCLUDE_DIR})
target_link_libraries(urbantrench_gnss PUBLIC urbantrench_sdk urbantrench_core_internal Eigen3::Eigen)
target_compile_features(urbantrench_gnss PUBLIC cxx_std_17)
ut_project_warnings(urbantrench_gnss)
