# Evaluation report and plots: Stanford diagrams, error CDFs, the Markdown report.
find_package(PkgConfig REQUIRED)
pkg_check_modules(UT_REPORT_CAIRO REQUIRED IMPORTED_TARGET cairo)
# Fontconfig directly only to free its caches at exit (LeakSanitizer reports them otherwise).
pkg_check_modules(UT_REPORT_FONTCONFIG REQUIRED IMPORTED_TARGET fontconfig)

# CSV tables and atomic text files, for the report and for utrench-rtkpos (one library, so
# that the source is compiled once).
add_library(utrench_table_io STATIC src/table_io.cpp)
target_include_directories(utrench_table_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(utrench_table_io PUBLIC urbantrench_safeio)
target_compile_features(utrench_table_io PUBLIC cxx_std_17)
ut_project_warnings(utrench_table_io)

add_library(utrench_report STATIC
  src/plot_common.cpp
  src/stanford.cpp
  src/cdf_plot.cpp
  src/replay_data.cpp
  src/report.cpp)
target_include_directories(utrench_report PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(utrench_report PUBLIC PkgConfig::UT_REPORT_CAIRO utrench_table_io PRIVATE PkgConfig::UT_REPORT_FONTCONFIG)
target_compile_features(utrench_report PUBLIC cxx_std_17)
ut_project_warnings(utrench_report)

add_executable(utrench-stanford src/stanford_main.cpp)
target_link_libraries(utrench-stanford PRIVATE utrench_report)
ut_project_warnings(utrench-stanford)

add_executable(utrench-report src/report_main.cpp)
target_link_libraries(utrench-report PRIVATE utrench_report)
ut_project_warnings(utrench-report)

# RTKLIB solutions as epochs.csv rows; needs the truth reader of tools/gnss.
if(TARGET urbantrench_gnss)
  add_library(utrench_rtkpos STATIC src/rtklib_pos.cpp)
  target_include_directories(utrench_rtkpos PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(utrench_rtkpos PUBLIC urbantrench_gnss urbantrench_core_internal Eigen3::Eigen utrench_table_io)
  target_compile_features(utrench_rtkpos PUBLIC cxx_std_17)
  ut_project_warnings(utrench_rtkpos)
  add_executable(utrench-rtkpos src/rtkpos_main.cpp)
  target_link_libraries(utrench-rtkpos PRIVATE utrench_rtkpos)
  ut_project_warnings(utrench-rtkpos)
  install(TARGETS utrench-rtkpos RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

install(TARGETS utrench-stanford utrench-report RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
