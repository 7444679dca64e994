// What the solver tests share: an owning solver handle and a solution's position.
#pragma once

#include <memory>

#include <Eigen/Core>
#include <gtest/gtest.h>

#include "urbantrench/ut.h"

namespace ut_test {

struct SolverDeleter {
    void operator()(ut_solver *s) const { ut_solver_destroy(s); }
};
using SolverPtr = std::unique_ptr<ut_solver, SolverDeleter>;

// A solver without a map; a configuration it refuses fails the calling test.
inline SolverPtr make_solver(const ut_solver_config &c) {
    ut_solver *s = nullptr;
    EXPECT_EQ(ut_solver_create(&c, nullptr, &s), UT_OK);
    return SolverPtr(s);
}

inline Eigen::Vector3d position(const ut_solution &sol) {
    return {sol.ecef_m[0], sol.ecef_m[1], sol.ecef_m[2]};
}

inline double error_m(const ut_solution &sol, const Eigen::Vector3d &truth) {
    return (position(sol) - truth).norm();
}

}  // namespace ut_test
