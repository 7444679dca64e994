# Integrity monitoring: the distribution functions against Boost.Math, the subset solutions
# against fresh least-squares solves, the protection-level equation evaluated independently,
# injected faults through ut_solve().
find_package(Boost REQUIRED)
ut_add_gtest(ut_integrity_test statistics_test.cpp monitor_test.cpp fault_injection_test.cpp
  LIBS Eigen3::Eigen Boost::headers)
# Its own binary: it replaces the global allocation functions.
ut_add_gtest(ut_integrity_alloc_test alloc_test.cpp LIBS Eigen3::Eigen)
