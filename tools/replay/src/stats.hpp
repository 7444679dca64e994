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

    // At the alert limit (alert_limit_m): epochs whose PL is below it (the PL is available
    // for a service with that limit), and hazardous ones among them (error >= the limit).
    long pl_below_alert[5] = {0, 0, 0, 0, 0};
    long hazardous[5] = {0, 0, 0, 0, 0};
    double max_error_h_ok_m = 0.0;  // largest horizontal error of a solution reported UT_OK
    long fde_exclusions = 0;        // satellites excluded by FDE, summed over epochs
    long integrity_failed = 0;      // epochs UT_ERR_INTEGRITY_FAILED
    long integrity_unavailable = 0; // epochs UT_ERR_INTEGRITY_UNAVAILABLE
    double alert_limit_m = 40.0;

    // The PLs in the order above against err_h, |err_u|, err_h, |err_u|, err_3d.
    void add_bounds(const double pl_m[5], double err_h, double err_u, double err_3d);
};

}  // namespace ut::replay
