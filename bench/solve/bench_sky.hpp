// The sky solve_bench and motion_cost solve: n satellites over a street, GPS + Galileo, 2 m
// of noise on the ranges so the iterations do real work; and, for a drive with Doppler and
// carrier, each satellite's rate and carrier.
#pragma once

#include <cmath>
#include <random>
#include <vector>

#include "solve/synthetic.hpp"
#include "urbantrench/ut.h"

namespace ut_bench {

inline void make_sky_epoch(int n, ut_epoch *e) {
    ut_test::Scene sc;
    sc.lateral_offset_m = 1.0;
    std::vector<ut_test::SynthSat> sky;
    std::mt19937_64 rng(static_cast<uint64_t>(n));
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    for (int i = 0; i < n; ++i) {
        const double az = std::fmod(137.5 * i, 360.0), el = 10.0 + 75.0 * uni(rng);
        sky.push_back({i % 2 ? UT_CONSTELLATION_GALILEO : UT_CONSTELLATION_GPS, i / 2 + 1, az, el});
    }
    ut_test::make_epoch(sc, sky, e);
    std::normal_distribution<double> noise(0.0, 2.0);
    for (int i = 0; i < n; ++i) e->sats[i].pseudorange_m += noise(rng);
}

// Rates and carriers of a parked receiver (what they say matters less than that the
// velocity estimation and the carrier filter run).
inline void fill_motion(ut_epoch *e) {
    for (size_t i = 0; i < e->num_satellites; ++i) {
        const double k = static_cast<double>(i);
        ut_satellite_motion &m = e->motion[i];
        m.flags = UT_MOTION_RANGE_RATE | UT_MOTION_CARRIER;
        m.sat_velocity_ecef_mps[0] = 3000.0 * std::cos(1.3 * k);
        m.sat_velocity_ecef_mps[1] = 3000.0 * std::sin(1.3 * k);
        m.pseudorange_rate_mps = 300.0 * std::sin(0.7 * k);
        m.carrier_range_m = e->sats[i].pseudorange_m + 17.0 * k;
    }
}

}  // namespace ut_bench
