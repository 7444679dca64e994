// Fault detection and exclusion, subsets and pairs included, allocate nothing per epoch.
#include <gtest/gtest.h>

#define UT_COUNT_MALLOC_TOO
#include "common/counting_allocator.hpp"
#include "solve/synthetic.hpp"
#include "urbantrench/ut.h"

namespace {

TEST(IntegrityAllocation, ExclusionsAndPairsAllocateNothing) {
    ut_test::Scene sc;
    sc.lateral_offset_m = 1.5;
    const std::vector<ut_test::SynthSat> sky = ut_test::robust_sky(sc, 9, 3, 2, 2, true);
    static ut_epoch e;
    static ut_result r;
    ut_test::make_epoch(sc, sky, &e);
    e.sats[1].pseudorange_m += 700.0;
    e.sats[5].pseudorange_m -= 1200.0;
    ut_solver_config c = ut_solver_config_default();
    c.nlos_fault_prob = 0.3;        // priors that call for pair fault modes
    c.max_unmonitored_prob = 1e-6;
    ut_solver *s = nullptr;
    ASSERT_EQ(ut_solver_create(&c, nullptr, &s), UT_OK);
    ut_solve(s, &e, &r);  // warm-up (lazy library initialisation)
    g_allocations = 0;
    g_counting = true;
    ut_solve(s, &e, &r);
    g_counting = false;
    EXPECT_EQ(g_allocations.load(), 0);
    int excluded = 0, pairs = 0;
    for (int m = 0; m < UT_NUM_MODES; ++m) {
        excluded += r.solutions[m].integrity.num_excluded;
        if (r.solutions[m].integrity.num_fault_modes > r.solutions[m].num_used) ++pairs;
    }
    EXPECT_GT(excluded, 0);
    EXPECT_GT(pairs, 0);
    ut_solver_destroy(s);
}

}  // namespace
