// What velocity estimation and carrier smoothing add to a probabilistic epoch, counted in
// instructions rather than timed: run it under callgrind, whose counts do not depend on the
// machine's load (docs/calibration.md step 8):
//     valgrind --tool=callgrind --toggle-collect=ut_solve build/rel/bench/solve/ut_motion_cost none
//     ... ut_motion_cost motion     (rates and carriers, smoothing on)
//     ... ut_motion_cost rates      (rates and carriers, smoothing off: the velocity alone)
// The sky is solve_bench's 32 satellites, 200 epochs 0.2 s apart. Prints a checksum of the
// solutions so that the solves cannot be optimised away.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>

#include "solve/synthetic.hpp"
#include "urbantrench/ut.h"

int main(int argc, char **argv) {
    const char *kind = argc > 1 ? argv[1] : "";
    const bool motion = std::strcmp(kind, "motion") == 0 || std::strcmp(kind, "rates") == 0;
    if (!motion && std::strcmp(kind, "none") != 0) {
        std::fprintf(stderr, "usage: ut_motion_cost none|rates|motion\n");
        return 64;
    }
    constexpr int n = 32;
    ut_test::Scene sc;
    sc.lateral_offset_m = 1.0;
    std::vector<ut_test::SynthSat> sky;
    std::mt19937_64 rng(n);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    for (int i = 0; i < n; ++i)
        sky.push_back({i % 2 ? UT_CONSTELLATION_GALILEO : UT_CONSTELLATION_GPS, i / 2 + 1, std::fmod(137.5 * i, 360.0),
                       10.0 + 75.0 * uni(rng)});
    static ut_epoch e;
    static ut_result r;
    ut_test::make_epoch(sc, sky, &e);
    std::normal_distribution<double> noise(0.0, 2.0);
    for (int i = 0; i < n; ++i) e.sats[i].pseudorange_m += noise(rng);
    for (int i = 0; motion && i < n; ++i) {
        e.motion[i].flags = UT_MOTION_RANGE_RATE | UT_MOTION_CARRIER;
        e.motion[i].sat_velocity_ecef_mps[0] = 3000.0 * std::cos(1.3 * i);
        e.motion[i].sat_velocity_ecef_mps[1] = 3000.0 * std::sin(1.3 * i);
        e.motion[i].pseudorange_rate_mps = 300.0 * std::sin(0.7 * i);
        e.motion[i].carrier_range_m = e.sats[i].pseudorange_m + 17.0 * i;
    }
    ut_solver_config c = ut_solver_config_default();
    c.modes = UT_MODE_BIT(UT_MODE_PROBABILISTIC);
    c.carrier_smoothing = std::strcmp(kind, "rates") == 0 ? 0 : 1;
    ut_solver *s = nullptr;
    if (ut_solver_create(&c, nullptr, &s) != UT_OK) return 1;
    double sum = 0.0;
    for (int k = 0; k < 200; ++k) {
        e.tow_s += 0.2;
        ut_solve(s, &e, &r);
        sum += r.solutions[UT_MODE_PROBABILISTIC].ecef_m[0];
    }
    ut_solver_destroy(s);
    std::printf("%s: checksum %.3f\n", kind, sum);
    return 0;
}
