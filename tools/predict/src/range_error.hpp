// The real range error of a drive with ground truth, as docs/calibration.md defines it
// (and tools/evidence-fit computes it): the pseudorange less the range from the true
// position with the Earth's rotation during the flight, less the epoch's receiver clock
// of the constellation taken as the consensus of its satellites. Header-only so that
// utrench-skymask and its test share one rule.
#pragma once

#include <cmath>
#include <vector>

#include <Eigen/Core>

namespace ut::predict {

constexpr double kOmegaEarth_rad_s = 7.2921151467e-5;  // WGS84 / IS-GPS-200
constexpr double kSpeedOfLight_m_s = 299792458.0;

// Range in metres from the receiver (ECEF at reception) to the satellite (ECEF at
// transmission, in the frame of that instant), with the Sagnac term.
inline double geometric_range_m(const Eigen::Vector3d &sat_ecef_m, const Eigen::Vector3d &rcv_ecef_m) {
    return (sat_ecef_m - rcv_ecef_m).norm() +
           kOmegaEarth_rad_s * (sat_ecef_m.x() * rcv_ecef_m.y() - sat_ecef_m.y() * rcv_ecef_m.x()) / kSpeedOfLight_m_s;
}

// The epoch's clock of one constellation from its satellites' (pseudorange - range) values
// in metres: the value with the most values within window_m of it (ties to the smaller:
// NLOS only lengthens a range), refined as the mean of those. False, *clock_m untouched,
// when no two values agree. A median would carry the one-sided NLOS errors into the clock.
inline bool consensus_clock(const std::vector<double> &values, double *clock_m, double window_m = 5.0) {
    double best = 0.0;
    long best_n = 0;
    for (const double c : values) {
        long n = 0;
        for (const double v : values) n += std::fabs(v - c) <= window_m;
        if (n > best_n || (n == best_n && c < best)) best = c, best_n = n;
    }
    if (best_n < 2) return false;
    double sum = 0.0;
    long count = 0;
    for (const double v : values)
        if (std::fabs(v - best) <= window_m) sum += v, ++count;
    *clock_m = sum / static_cast<double>(count);
    return true;
}

}  // namespace ut::predict
