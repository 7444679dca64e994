ut_add_gtest(ut_solve_test mixture_test.cpp solve_synthetic_test.cpp protection_test.cpp invalid_input_test.cpp
  evidence_test.cpp cn0_reference_test.cpp persistence_test.cpp motion_test.cpp create_in_test.cpp
  LIBS SQLite::SQLite3 Eigen3::Eigen)
# Its own binary: it replaces the global allocation functions.
ut_add_gtest(ut_solve_alloc_test alloc_test.cpp LIBS Eigen3::Eigen)
ut_add_gtest(ut_solve_evidence_alloc_test evidence_alloc_test.cpp LIBS Eigen3::Eigen)
