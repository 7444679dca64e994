// Evidence carried across epochs (ut.h "Evidence" step 1b and "Evidence carried across
// epochs"): a satellite whose residual called it NLOS a moment ago keeps part of that; a
// gap (loss of lock), another street, a rewound clock and a reset carry nothing (the
// solutions are then exactly a fresh solver's); solving one epoch again reads the same
// state, and of two solves of an epoch the better-explained one is carried.
#include <gtest/gtest.h>

#include <cmath>

#include "solve/solver_fixture.hpp"
#include "solve/synthetic.hpp"
#include "urbantrench/ut.h"

namespace {

using ut_test::make_solver;
using ut_test::Scene;
using ut_test::SolverPtr;
using ut_test::SynthSat;

constexpr double kFaultM = 60.0;

struct Fixture {
    Scene sc;
    std::vector<SynthSat> sky;
    size_t faulty = 0;  // a high LOS satellite
    ut_epoch clean, faulted;
    ut_test::SynthTruth truth;
};

void build(Fixture *f) {
    f->sky = ut_test::robust_sky(f->sc, 7, 2, 1, 1, false);
    f->truth = ut_test::make_epoch(f->sc, f->sky, &f->clean);
    double best_el = -1.0;
    for (size_t i = 0; i < f->sky.size(); ++i)
        if (f->truth.state[i] == 0 && f->sky[i].el_deg > best_el) best_el = f->sky[i].el_deg, f->faulty = i;
    f->faulted = f->clean;
    f->faulted.sats[f->faulty].pseudorange_m += kFaultM;
}

ut_solver_config persistent() {
    ut_solver_config c = ut_solver_config_default();
    c.cn0_evidence = 0;  // the residuals alone carry the fault's evidence
    return c;
}

ut_solver_config single_epoch() {
    ut_solver_config c = persistent();
    c.persistence_weight = 0.0;
    return c;
}

void expect_same(const ut_result &a, const ut_result &b) {
    for (int m = 0; m < UT_NUM_MODES; ++m) {
        EXPECT_EQ(a.solutions[m].status, b.solutions[m].status) << "mode " << m;
        for (int k = 0; k < 3; ++k) EXPECT_EQ(a.solutions[m].ecef_m[k], b.solutions[m].ecef_m[k]) << "mode " << m;
    }
    for (size_t i = 0; i < a.num_satellites; ++i) {
        EXPECT_EQ(a.sats[i].prob_los, b.sats[i].prob_los) << "sat " << i;
        EXPECT_EQ(a.sats[i].prob_blocked, b.sats[i].prob_blocked) << "sat " << i;
    }
}

ut_epoch at(const ut_epoch &e, double dt_s) {
    ut_epoch out = e;
    out.tow_s += dt_s;
    return out;
}

TEST(Persistence, RecentNlosEvidenceIsCarried) {
    static Fixture f;
    build(&f);
    SolverPtr p = make_solver(persistent()), s = make_solver(single_epoch());
    static ut_result r0, r1, single;
    ASSERT_EQ(ut_solve(p.get(), &f.faulted, &r0), UT_OK);
    const ut_epoch next = at(f.clean, 0.2);
    ASSERT_EQ(ut_solve(p.get(), &next, &r1), UT_OK);
    ASSERT_EQ(ut_solve(s.get(), &next, &single), UT_OK);
    const size_t i = f.faulty;
    const double before = r0.sats[i].prob_los, carried = r1.sats[i].prob_los, alone = single.sats[i].prob_los;
    EXPECT_LT(before, 0.1) << "the premise: the residual called the faulty satellite NLOS";
    EXPECT_GT(alone, 0.9) << "the premise: clean, on its own it is LOS";
    EXPECT_GT(carried, before);
    EXPECT_LT(carried, alone - 0.005);
    // Solving the same epoch again reads the same state.
    static ut_result again;
    ASSERT_EQ(ut_solve(p.get(), &next, &again), UT_OK);
    expect_same(again, r1);
}

TEST(Persistence, LossOfLockStreetChangeRewindAndResetCarryNothing) {
    static Fixture f;
    build(&f);
    static ut_result r, fresh_r;
    // A gap longer than persistence_max_gap_s.
    {
        SolverPtr p = make_solver(persistent()), fresh = make_solver(persistent());
        ASSERT_EQ(ut_solve(p.get(), &f.faulted, &r), UT_OK);
        const ut_epoch later = at(f.clean, persistent().persistence_max_gap_s + 0.5);
        ASSERT_EQ(ut_solve(p.get(), &later, &r), UT_OK);
        ASSERT_EQ(ut_solve(fresh.get(), &later, &fresh_r), UT_OK);
        expect_same(r, fresh_r);
    }
    // Another street: the axis turned by 90 deg.
    {
        SolverPtr p = make_solver(persistent()), fresh = make_solver(persistent());
        ASSERT_EQ(ut_solve(p.get(), &f.faulted, &r), UT_OK);
        Scene turned = f.sc;
        turned.street_azimuth_deg += 90.0;
        static ut_epoch crossing;
        ut_test::make_epoch(turned, f.sky, &crossing);
        crossing.tow_s += 0.2;
        // Some modes may fail in that geometry; what matters is that both solvers agree.
        EXPECT_EQ(ut_solve(p.get(), &crossing, &r), ut_solve(fresh.get(), &crossing, &fresh_r));
        ASSERT_EQ(r.solutions[UT_MODE_PROBABILISTIC].status, UT_OK);
        expect_same(r, fresh_r);
    }
    // A rewound clock, and an explicit reset.
    {
        SolverPtr p = make_solver(persistent()), fresh = make_solver(persistent());
        ASSERT_EQ(ut_solve(p.get(), &f.faulted, &r), UT_OK);
        const ut_epoch next = at(f.clean, 0.2);
        ASSERT_EQ(ut_solve(p.get(), &next, &r), UT_OK);
        const ut_epoch earlier = at(f.clean, -10.0);
        ASSERT_EQ(ut_solve(p.get(), &earlier, &r), UT_OK);
        ASSERT_EQ(ut_solve(fresh.get(), &earlier, &fresh_r), UT_OK);
        expect_same(r, fresh_r);

        ASSERT_EQ(ut_solve(p.get(), &f.faulted, &r), UT_OK);
        ASSERT_EQ(ut_solver_reset_evidence(p.get()), UT_OK);
        SolverPtr fresh2 = make_solver(persistent());
        ASSERT_EQ(ut_solve(p.get(), &next, &r), UT_OK);
        ASSERT_EQ(ut_solve(fresh2.get(), &next, &fresh_r), UT_OK);
        expect_same(r, fresh_r);
    }
}

// The single-epoch behaviour: with persistence_weight 0 and the fixed C/N0 curve, the second
// epoch of a drive is solved exactly as a fresh solver solves it.
TEST(Persistence, SingleEpochBehaviourStaysAvailable) {
    static Fixture f;
    build(&f);
    ut_solver_config c = ut_solver_config_default();
    c.persistence_weight = 0.0;
    c.cn0_reference_learned = 0;
    SolverPtr p = make_solver(c), fresh = make_solver(c);
    static ut_result r, fresh_r;
    for (size_t i = 0; i < f.faulted.num_satellites; ++i) f.faulted.sats[i].cn0_dbhz -= 6.0;
    ASSERT_EQ(ut_solve(p.get(), &f.faulted, &r), UT_OK);
    const ut_epoch next = at(f.clean, 0.2);
    ASSERT_EQ(ut_solve(p.get(), &next, &r), UT_OK);
    ASSERT_EQ(ut_solve(fresh.get(), &next, &fresh_r), UT_OK);
    expect_same(r, fresh_r);
}

// Two solves of one epoch (candidate streets): the one whose probabilistic solution explains
// the measurements better is carried, whichever came last.
TEST(Persistence, TheBetterExplainedSolveOfAnEpochIsCarried) {
    static Fixture f;
    build(&f);
    Scene wrong = f.sc;
    wrong.street_azimuth_deg += 90.0;
    static ut_epoch wrong_street;
    ut_test::make_epoch(wrong, f.sky, &wrong_street);
    // The same measurements as the faulted epoch, on the other street.
    for (size_t i = 0; i < wrong_street.num_satellites; ++i) wrong_street.sats[i] = f.faulted.sats[i];
    SolverPtr both = make_solver(persistent()), right_only = make_solver(persistent());
    static ut_result right_r, wrong_r, a, b;
    ASSERT_EQ(ut_solve(both.get(), &f.faulted, &right_r), UT_OK);
    ut_solve(both.get(), &wrong_street, &wrong_r);  // some modes may fail on the wrong street
    ASSERT_EQ(wrong_r.solutions[UT_MODE_PROBABILISTIC].status, UT_OK);
    ASSERT_GT(right_r.solutions[UT_MODE_PROBABILISTIC].log_likelihood,
              wrong_r.solutions[UT_MODE_PROBABILISTIC].log_likelihood)
        << "the premise: the true street explains the ranges better";
    ASSERT_EQ(ut_solve(right_only.get(), &f.faulted, &right_r), UT_OK);
    const ut_epoch next = at(f.clean, 0.2);
    ASSERT_EQ(ut_solve(both.get(), &next, &a), UT_OK);
    ASSERT_EQ(ut_solve(right_only.get(), &next, &b), UT_OK);
    expect_same(a, b);
}

}  // namespace
