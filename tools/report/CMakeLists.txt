# Evaluation report and plots: Stanford diagrams, error CDFs, the Markdown report.
find_package(PkgConfig REQUIRED)
pkg_check_modules(UT_REPORT_CAIRO REQUIRED IMPORTED_TARGET cairo)
# Fontconfig directly only to free its caches at exit (LeakSanitizer reports them otherwise).
pkg_check_modules(UT_REPORT_FONTCONFIG REQUIRED IMPORTED_TARGET fontconfig)

add_library(utrench_report STATIC
  src/table_io.cpp
  src/plot_common.cpp
  src/stanford.cpp
  src/cdf_plot.cpp
  src/replay_data.cpp
  src/report.cpp)
target_include_directories(utrench_report PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(utrench_report PUBLIC PkgConfig::UT_REPORT_CAIRO PRIVATE PkgConfig::UT_REPORT_FONTCONFIG)
ut_project_warnings(utrench_report)

add_executable(utrench-stanford src/stanford_main.cpp)
target_link_libraries(utrench-stanford PRIVATE utrench_report)
ut_project_warnings(utrench-stanford)

add_executable(utrench-report src/report_main.cpp)
target_link_libraries(utrench-report PRIVATE utrench_report)
ut_project_warnings(utrench-report)

install(TARGETS utrench-stanford utrench-report RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
