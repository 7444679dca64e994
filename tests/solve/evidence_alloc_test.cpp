// The evidence carried across epochs allocates nothing: a drive of epochs (each one
// committing the last, learning the C/N0 reference and carrying the states, with Doppler
// velocity, carrier smoothing and the prediction), re-solves of one epoch, and the
// reference's get, seed and reset. Its own binary: it replaces the
// global allocation functions (tests/common/counting_allocator.hpp).
#include <gtest/gtest.h>

#include <cmath>

#define UT_COUNT_MALLOC_TOO
#include "common/counting_allocator.hpp"
#include "solve/synthetic.hpp"
#include "urbantrench/ut.h"

namespace {

TEST(Allocation, EvidenceAcrossEpochsAllocatesNothing) {
    ut_test::Scene sc;
    sc.cn0_los_zenith_dbhz = 35.0;
    const std::vector<ut_test::SynthSat> sky = ut_test::robust_sky(sc, 7, 3, 2, 0, true);
    static ut_epoch e;
    static ut_result r;
    static ut_cn0_reference p;
    ut_test::make_epoch(sc, sky, &e);
    for (size_t i = 0; i < e.num_satellites; ++i) {  // a parked receiver's rates and carriers
        e.motion[i].flags = UT_MOTION_RANGE_RATE | UT_MOTION_CARRIER;
        e.motion[i].sat_velocity_ecef_mps[0] = 3000.0 * std::cos(static_cast<double>(i));
        e.motion[i].sat_velocity_ecef_mps[1] = 3000.0 * std::sin(static_cast<double>(i));
        e.motion[i].pseudorange_rate_mps = 100.0 + static_cast<double>(i);
        e.motion[i].carrier_range_m = e.sats[i].pseudorange_m;
    }
    ut_solver_config c = ut_solver_config_default();
    c.carrier_smoothing = 1;
    ut_solver *s = nullptr;
    ASSERT_EQ(ut_solver_create(&c, nullptr, &s), UT_OK);
    ASSERT_EQ(ut_solve(s, &e, &r), UT_OK);  // warm-up (lazy library initialisation)
    g_allocations = 0;
    g_counting = true;
    int failures = 0;
    for (int k = 1; k <= 30; ++k) {
        e.tow_s += 0.2;
        // Only the probabilistic mode feeds the memory; others may lack satellites here.
        ut_solve(s, &e, &r);
        failures += r.solutions[UT_MODE_PROBABILISTIC].status != UT_OK;
        ut_solve(s, &e, &r);  // the same epoch again
        failures += r.solutions[UT_MODE_PROBABILISTIC].status != UT_OK;
        ut_prediction pred;
        failures += ut_solver_predict(s, e.gps_week, e.tow_s + 0.2, &pred) != UT_OK;
        failures += std::isnan(r.velocity_enu_mps[0]);
    }
    failures += ut_solver_cn0_reference_get(s, &p) != UT_OK;
    failures += ut_solver_cn0_reference_seed(s, &p) != UT_OK;
    failures += ut_solver_reset_evidence(s) != UT_OK;
    g_counting = false;
    EXPECT_EQ(failures, 0);
    EXPECT_EQ(g_allocations.load(), 0);
    EXPECT_GT(p.weight[UT_CONSTELLATION_GPS][0] + p.weight[UT_CONSTELLATION_GPS][1] +
                  p.weight[UT_CONSTELLATION_GPS][2] + p.weight[UT_CONSTELLATION_GPS][3] +
                  p.weight[UT_CONSTELLATION_GPS][4] + p.weight[UT_CONSTELLATION_GPS][5],
              0.0)
        << "the premise: the drive taught the reference something";
    ut_solver_destroy(s);
}

}  // namespace
