// ut_solve allocates nothing: global operator new/delete (and, outside the sanitizers,
// malloc/calloc/realloc) are replaced by the counting versions of
// tests/common/counting_allocator.hpp in this test binary.
#include <gtest/gtest.h>

#include <vector>

#define UT_COUNT_MALLOC_TOO
#include "common/counting_allocator.hpp"
#include "solve/synthetic.hpp"
#include "urbantrench/ut.h"

namespace {

TEST(Allocation, SolveAllocatesNothingInAnyMode) {
    ut_test::Scene sc;
    sc.lateral_offset_m = 1.5;
    const std::vector<ut_test::SynthSat> sky = ut_test::robust_sky(sc, 7, 3, 2, 2, true);
    static ut_epoch e;
    static ut_result r;
    static ut_gnss_measurement_corrections mc;
    ut_test::make_epoch(sc, sky, &e);
    for (ut_mixture_method method : {UT_MIXTURE_CLOSED_FORM, UT_MIXTURE_ENUMERATION}) {
        for (ut_prob_form form : {UT_PROB_RAMP, UT_PROB_NORMAL_CDF}) {
            ut_solver_config c = ut_solver_config_default();
            c.mixture = method;
            c.prob_form = form;
            c.ramp_width_los_deg = c.ramp_width_reflection_deg = 20.0;  // many hypotheses
            e.street_override.w_left_spread_m = 0.5;
            e.street_override.h_right_spread_m = 2.0;
            ut_solver *s = nullptr;
            ASSERT_EQ(ut_solver_create(&c, nullptr, &s), UT_OK);
            ASSERT_EQ(ut_solve(s, &e, &r), UT_OK);  // warm-up (lazy library initialisation)
            g_allocations = 0;
            g_counting = true;
            const ut_status st = ut_solve(s, &e, &r);
            const ut_status st2 = ut_result_to_measurement_corrections(&r, UT_MODE_PROBABILISTIC, &mc);
            g_counting = false;
            EXPECT_EQ(st, UT_OK);
            EXPECT_EQ(st2, UT_OK);
            EXPECT_EQ(g_allocations.load(), 0) << "method " << method << " form " << form;
            if (method == UT_MIXTURE_ENUMERATION) {
                EXPECT_GT(r.hypotheses_evaluated, 1u);
            }
            ut_solver_destroy(s);
        }
    }
    // The counter itself works.
    g_allocations = 0;
    g_counting = true;
    int *p = new int(3);
    g_counting = false;
    delete p;
    EXPECT_GE(g_allocations.load(), 1);
}

// A solver in the caller's memory: neither its creation nor any solve allocates, in any mode.
TEST(Allocation, CreateInAndSolvesAllocateNothing) {
    ut_test::Scene sc;
    static ut_epoch e;
    static ut_result r;
    {  // warm-up through a heap solver (the C library's lazy initialisation)
        ut_test::make_epoch(sc, ut_test::robust_sky(sc, 7, 3, 2, 2, true), &e);
        ut_solver *w = nullptr;
        ASSERT_EQ(ut_solver_create(nullptr, nullptr, &w), UT_OK);
        ASSERT_EQ(ut_solve(w, &e, &r), UT_OK);
        ut_solver_destroy(w);
    }
    size_t need = 0;
    ASSERT_EQ(ut_solver_memory_size(nullptr, &need), UT_OK);
    std::vector<unsigned char> memory(need);
    // The epochs first (make_epoch allocates), then the counted calls.
    std::vector<ut_epoch> epochs(20);
    for (size_t k = 0; k < epochs.size(); ++k) {
        sc.lateral_offset_m = -2.0 + 0.2 * static_cast<double>(k);
        ut_test::make_epoch(sc, ut_test::robust_sky(sc, 7, 3, 2, 2, true), &epochs[k]);
        epochs[k].tow_s += 0.2 * static_cast<double>(k);
    }
    for (ut_mixture_method method : {UT_MIXTURE_CLOSED_FORM, UT_MIXTURE_ENUMERATION}) {
        ut_solver_config c = ut_solver_config_default();
        c.mixture = method;
        c.antenna_height_m = sc.antenna_height_m;
        g_allocations = 0;
        g_counting = true;
        ut_solver *s = nullptr;
        const ut_status cs = ut_solver_create_in(&c, nullptr, memory.data(), memory.size(), &s);
        int solved = 0;
        for (int round = 0; round < 5; ++round)
            for (const ut_epoch &ep : epochs) solved += ut_solve(s, &ep, &r) == UT_OK;
        ut_solver_destroy(s);
        g_counting = false;
        EXPECT_EQ(cs, UT_OK);
        EXPECT_EQ(solved, 5 * static_cast<int>(epochs.size()));
        EXPECT_EQ(g_allocations.load(), 0) << "method " << method;
    }
}

}  // namespace
