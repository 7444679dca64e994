# The SDK links only Eigen and SQLite. Every .cpp under sdk/ belongs to it, so that
# each part (trench, map, solve, integrity) can add files without touching this list.
file(GLOB_RECURSE UT_SDK_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
add_library(urbantrench_sdk ${UT_SDK_SOURCES})
add_library(UrbanTrench::sdk ALIAS urbantrench_sdk)
set_target_properties(urbantrench_sdk PROPERTIES OUTPUT_NAME urbantrench EXPORT_NAME sdk
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
target_include_directories(urbantrench_sdk
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(urbantrench_sdk PRIVATE Eigen3::Eigen SQLite::SQLite3 Threads::Threads)
target_compile_definitions(urbantrench_sdk PRIVATE EIGEN_MPL2_ONLY)
ut_project_warnings(urbantrench_sdk)
# The map reader checks maps against schema/trench_map.sql, embedded at build time.
include(${CMAKE_CURRENT_SOURCE_DIR}/map/schema.cmake)
install(TARGETS urbantrench_sdk EXPORT UrbanTrenchTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT sdk LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT sdk)
