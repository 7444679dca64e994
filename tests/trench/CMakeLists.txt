ut_add_gtest(trench_classify_test classify_test.cpp)
ut_add_gtest(trench_openings_test openings_test.cpp)

# The public header compiles as C99 on its own, with strict warnings.
add_executable(trench_header_c_test header_c_test.c)
target_link_libraries(trench_header_c_test PRIVATE urbantrench_sdk m)
set_target_properties(trench_header_c_test PROPERTIES C_STANDARD 99 C_EXTENSIONS OFF LINKER_LANGUAGE CXX)
ut_project_warnings(trench_header_c_test)
add_test(NAME trench.header_compiles_as_c99 COMMAND trench_header_c_test)
