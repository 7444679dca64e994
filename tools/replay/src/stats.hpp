// Error statistics of a replay: percentiles and protection-level failure shares.
#pragma once

#include <vector>

namespace ut::replay {

// Percentile p in [0, 100] of values (linear interpolation between order statistics,
// the "type 7" rule); NaN for an empty set. values is copied and sorted.
double percentile(std::vector<double> values, double p);

struct ModeStats {
    long epochs = 0;  // observation epochs given to the solver (or that could not be)
    long solved = 0;
    // Filled only for solved epochs that have a truth position.
    std::vector<double> err_h_m, err_3d_m;
    long bounded_checks[5] = {0, 0, 0, 0, 0};  // hpl, vpl, utpl_h, utpl_v, utpl_3d: epochs checked
    long bound_failures[5] = {0, 0, 0, 0, 0};  // ... where the PL was below the error

    // The PLs in the order above against err_h, |err_u|, err_h, |err_u|, err_3d.
    void add_bounds(const double pl_m[5], double err_h, double err_u, double err_3d);
};

}  // namespace ut::replay
