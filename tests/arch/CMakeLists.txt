# Cross-architecture agreement (make test-arm): ut_arch_dump prints every number of a fixed
# set of solves; a build for another CPU compares its output with this machine's.
add_executable(ut_arch_dump arch_dump.cpp)
target_link_libraries(ut_arch_dump PRIVATE urbantrench_sdk urbantrench_core_internal Eigen3::Eigen)
target_include_directories(ut_arch_dump PRIVATE ${PROJECT_SOURCE_DIR}/sdk ${PROJECT_SOURCE_DIR}/tests)
target_compile_features(ut_arch_dump PRIVATE cxx_std_17)
ut_project_warnings(ut_arch_dump)

# UT_HOST_ARCH_DUMP: the host's ut_arch_dump (a build for this machine). Given, as in a
# cross build, the target's output (run through CMAKE_CROSSCOMPILING_EMULATOR) is compared
# with the host's. Without it the program compares its output with itself (a smoke test).
set(UT_HOST_ARCH_DUMP "" CACHE FILEPATH "ut_arch_dump built for the host, to compare a cross build with")
if(UT_HOST_ARCH_DUMP)
  set(ut_arch_host ${UT_HOST_ARCH_DUMP})
elseif(CMAKE_CROSSCOMPILING)
  message(STATUS "UT_HOST_ARCH_DUMP not set: arch.same_numbers_as_host has nothing to compare with")
  return()
else()
  set(ut_arch_host $<TARGET_FILE:ut_arch_dump>)
endif()
add_test(NAME arch.same_numbers_as_host
  COMMAND ${CMAKE_COMMAND} -DHOST=${ut_arch_host} -DTARGET=$<TARGET_FILE:ut_arch_dump>
          "-DEMULATOR=${CMAKE_CROSSCOMPILING_EMULATOR}" -DWORK=${CMAKE_CURRENT_BINARY_DIR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/compare.cmake)
set_tests_properties(arch.same_numbers_as_host PROPERTIES TIMEOUT 300)
