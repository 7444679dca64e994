// ut_solve allocates nothing: global operator new/delete (and, outside the sanitizers,
// malloc/calloc/realloc) are replaced by the counting versions of
// tests/common/counting_allocator.hpp in this test binary.
#include <gtest/gtest.h>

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

}  // namespace
