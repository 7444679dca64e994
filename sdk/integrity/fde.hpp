// Fault detection and exclusion around any mode's solver: solve, test, exclude the most
// likely faulty satellite, solve again, up to a number of exclusions. The mode supplies its
// own solve and its rows (with their fault priors) through Problem; the test and the ranking
// are monitor()'s.
#pragma once

#include "integrity/monitor.hpp"
#include "urbantrench/ut.h"

namespace ut::integrity {

class Problem {
public:
    // Solves the mode with the satellites excluded so far; UT_OK or its failure status.
    virtual ut_status solve() = 0;
    // The rows of the last successful solve.
    virtual Rows rows() = 0;
    // East-north-up rotation at the last solution.
    virtual Eigen::Matrix3d enu() = 0;
    // Leaves out the satellite of this row from now on.
    virtual void exclude_row(int row) = 0;

protected:
    ~Problem() = default;
};

struct Outcome {
    ut_status status = UT_OK;  // the solve's, or UT_ERR_COVARIANCE_NOT_FINITE
    int num_excluded = 0;
    bool failed = false;       // still detected after the allowed exclusions
    Result monitor;            // of the last solution
};

// max_exclusions: [0, 8]. Nothing is allocated.
Outcome solve_with_fde(Problem &problem, const Settings &settings, int max_exclusions, Workspace *ws);

}  // namespace ut::integrity
