ut_add_benchmark(ut_solve_bench solve_bench.cpp LIBS Eigen3::Eigen)
# Not a Google Benchmark: an instruction count under callgrind (its header says how).
add_executable(ut_motion_cost motion_cost.cpp)
target_link_libraries(ut_motion_cost PRIVATE urbantrench_sdk urbantrench_core_internal Eigen3::Eigen)
target_include_directories(ut_motion_cost PRIVATE ${PROJECT_SOURCE_DIR}/sdk ${PROJECT_SOURCE_DIR}/tests)
target_compile_features(ut_motion_cost PRIVATE cxx_std_17)
ut_project_warnings(ut_motion_cost)
