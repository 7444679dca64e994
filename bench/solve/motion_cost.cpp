// What velocity estimation and carrier smoothing add to a probabilistic epoch, counted in
// instructions rather than timed: run it under callgrind, whose counts do not depend on the
// machine's load (docs/calibration.md step 8):
//     valgrind --tool=callgrind --toggle-collect=ut_solve build/rel/bench/solve/ut_motion_cost none
//     ... ut_motion_cost motion     (rates and carriers, smoothing on)
//     ... ut_motion_cost rates      (rates and carriers, smoothing off: the velocity alone)
// The sky is solve_bench's 32 satellites, 200 epochs 0.2 s apart. Prints a checksum of the
// solutions so that the solves cannot be optimised away.
#include <cstdio>
#include <cstring>

#include "bench_sky.hpp"
#include "urbantrench/ut.h"

int main(int argc, char **argv) {
    const char *kind = argc > 1 ? argv[1] : "";
    const bool motion = std::strcmp(kind, "motion") == 0 || std::strcmp(kind, "rates") == 0;
    if (!motion && std::strcmp(kind, "none") != 0) {
        std::fprintf(stderr, "usage: ut_motion_cost none|rates|motion\n");
        return 64;
    }
    static ut_epoch e;
    static ut_result r;
    ut_bench::make_sky_epoch(32, &e);
    if (motion) ut_bench::fill_motion(&e);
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
