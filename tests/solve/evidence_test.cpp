// The evidence beyond the geometry in the probabilistic mode (ut.h "Evidence"): the prior
// floor and the C/N0 likelihood against Bayes' rule written out here, the residual
// evidence against the solution without the faulty satellite, the closed form against the
// enumeration with the evidence on, and the log-likelihood against its hand sum.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "solve/solver_fixture.hpp"
#include "solve/synthetic.hpp"
#include "urbantrench/ut.h"

namespace {

using ut_test::Scene;
using ut_test::SynthSat;

using ut_test::make_solver;
using ut_test::position;
using ut_test::SolverPtr;

ut_solver_config geometry_only() {
    ut_solver_config c = ut_solver_config_default();
    c.prior_floor = 0.0;
    c.cn0_evidence = 0;
    c.residual_evidence = 0;
    c.state_decision = UT_DECISION_GEOMETRY;
    c.integrity_monitoring = 0;  // the evidence alone: no exclusion moves the report point
    return c;
}

// An open sky spread over azimuth and elevation (every satellite well above low facades).
std::vector<SynthSat> open_sky() {
    const double az_el[][2] = {{0, 20},  {72, 35},  {144, 50}, {216, 25}, {288, 40},
                               {30, 70}, {180, 80}, {110, 18}, {250, 60}, {330, 30}};
    std::vector<SynthSat> out;
    int prn = 1;
    for (const auto &ae : az_el) out.push_back({UT_CONSTELLATION_GPS, prn++, ae[0], ae[1]});
    return out;
}

double gauss_log(double x, double mean, double sigma) {
    return -0.5 * std::pow((x - mean) / sigma, 2.0);
}

TEST(Evidence, PriorFloorAndCn0FollowBayesRule) {
    Scene sc;
    const std::vector<SynthSat> sky = ut_test::robust_sky(sc, 6, 3, 2, 2, false);
    ut_epoch e;
    ut_test::make_epoch(sc, sky, &e);
    const double cn0s[] = {50.0, 44.0, 38.0, 31.0, 25.0};
    for (size_t i = 0; i < e.num_satellites; ++i) e.sats[i].cn0_dbhz = cn0s[i % 5];
    // The corrected mode alone: the per-satellite report is then at its solution, which
    // the evidence does not touch, so both runs report the same geometric prior point.
    ut_solver_config a = geometry_only();
    a.modes = UT_MODE_BIT(UT_MODE_CORRECTED);
    a.ramp_width_los_deg = a.ramp_width_reflection_deg = 30.0;  // fractional priors too
    ut_solver_config b = a;
    b.prior_floor = 0.07;
    b.cn0_evidence = 1;
    b.cn0_los_zenith_dbhz = 48.0;
    b.cn0_los_rolloff_db = 12.0;
    b.cn0_sigma_db = 3.5;
    b.cn0_reflection_loss_db = 7.0;
    b.cn0_reference_learned = 0;  // the configured curve, whose Bayes rule is worked out below
    SolverPtr sa = make_solver(a), sb = make_solver(b);
    ut_result ra, rb;
    ASSERT_EQ(ut_solve(sa.get(), &e, &ra), UT_OK);
    ASSERT_EQ(ut_solve(sb.get(), &e, &rb), UT_OK);
    int fractional = 0;
    for (size_t i = 0; i < e.num_satellites; ++i) {
        const ut_sat_result &ga = ra.sats[i];
        double prior[4] = {ga.prob_los, ga.prob_one_reflection, ga.prob_two_reflections, ga.prob_blocked};
        if (prior[0] > 0.01 && prior[0] < 0.99) ++fractional;
        // Floor: P0 -> f + (1 - 2f) P0, the NLOS states scaled to the rest (all of it on
        // BLOCKED when the geometry left none).
        const double q0 = b.prior_floor + (1.0 - 2.0 * b.prior_floor) * prior[0];
        const double nlos = 1.0 - prior[0];
        if (nlos > 1e-12) {
            for (int s = 1; s < 4; ++s) prior[s] *= (1.0 - q0) / nlos;
        } else {
            prior[1] = prior[2] = 0.0;
            prior[3] = 1.0 - q0;
        }
        prior[0] = q0;
        // Likelihood: N(cn0; LOS mean - bounces * loss, sigma), bounces 0, 1, 2, 1.
        const double se = std::sin(ga.elevation_deg * ut_test::kDeg);
        const double los_mean = b.cn0_los_zenith_dbhz - b.cn0_los_rolloff_db * (1.0 - se) * (1.0 - se);
        const double bounces[4] = {0, 1, 2, 1};
        double ll[4], best = -1e300;
        for (int s = 0; s < 4; ++s) {
            ll[s] = gauss_log(e.sats[i].cn0_dbhz, los_mean - bounces[s] * b.cn0_reflection_loss_db,
                              b.cn0_sigma_db);
            if (prior[s] > 0.0) best = std::fmax(best, ll[s]);
        }
        double post[4], total = 0.0;
        for (int s = 0; s < 4; ++s) {
            post[s] = prior[s] > 0.0 ? prior[s] * std::exp(std::fmax(ll[s] - best, -6.0)) : 0.0;
            total += post[s];
        }
        const ut_sat_result &gb = rb.sats[i];
        ASSERT_NEAR(gb.elevation_deg, ga.elevation_deg, 1e-12);
        // The solver takes the elevation in the street's frame at its reference point, a few
        // metres from the reported one (~1e-6 rad apart).
        EXPECT_NEAR(gb.prob_los, post[0] / total, 2e-5) << "satellite " << i;
        EXPECT_NEAR(gb.prob_one_reflection, post[1] / total, 2e-5) << "satellite " << i;
        EXPECT_NEAR(gb.prob_two_reflections, post[2] / total, 2e-5) << "satellite " << i;
        EXPECT_NEAR(gb.prob_blocked, post[3] / total, 2e-5) << "satellite " << i;
    }
    EXPECT_GT(fractional, 0);
    // A strong LOS signal raises P0, a weak one lowers it (the direction, on its own).
    for (size_t i = 0; i < e.num_satellites; ++i) {
        if (ra.sats[i].prob_los > 0.2 && ra.sats[i].prob_los < 0.8 && e.sats[i].cn0_dbhz <= 31.0) {
            EXPECT_LT(rb.sats[i].prob_los, ra.sats[i].prob_los);
        }
    }
}

TEST(Evidence, ResidualsRejectAGrossErrorTheTrenchCallsLos) {
    // All satellites LOS by geometry; one carries a 60 m error nothing predicts (a
    // reflection off a building missing from the map). Without residual evidence the floor
    // alone keeps it mostly LOS and the error leaks into the solution; with it the
    // unmodelled (BLOCKED) state takes the satellite and the solution returns close to the
    // one without the satellite: the noise-free truth.
    Scene sc;
    sc.walls = {8.0, 10.0, 3.0, 3.0};  // low facades: open sky
    const std::vector<SynthSat> sky = open_sky();
    ut_epoch e;
    const ut_test::SynthTruth t = ut_test::make_epoch(sc, sky, &e);
    for (int state : t.state) ASSERT_EQ(state, 0);
    size_t worst = 0;  // the highest satellite: its error moves the height most
    for (size_t i = 0; i < sky.size(); ++i)
        if (sky[i].el_deg > sky[worst].el_deg) worst = i;
    e.sats[worst].pseudorange_m += 60.0;
    ut_solver_config off = ut_solver_config_default();
    off.residual_evidence = 0;
    off.modes = UT_MODE_BIT(UT_MODE_PROBABILISTIC) | UT_MODE_BIT(UT_MODE_STANDARD);
    // The residual evidence alone (fault exclusion would take the satellite out before it
    // has a say: tests/integrity covers that).
    off.integrity_monitoring = 0;
    ut_solver_config on = off;
    on.residual_evidence = 1;
    SolverPtr s_off = make_solver(off), s_on = make_solver(on);
    ut_result r_off, r_on;
    ASSERT_EQ(ut_solve(s_off.get(), &e, &r_off), UT_OK);
    ASSERT_EQ(ut_solve(s_on.get(), &e, &r_on), UT_OK);
    const double err_off = (position(r_off.solutions[UT_MODE_PROBABILISTIC]) - t.ecef).norm();
    const double err_on = (position(r_on.solutions[UT_MODE_PROBABILISTIC]) - t.ecef).norm();
    std::printf("60 m fault: error %.2f m without residual evidence, %.2f m with; P(blocked) %.3f, %.3f\n",
                err_off, err_on, r_off.sats[worst].prob_blocked, r_on.sats[worst].prob_blocked);
    EXPECT_GT(err_off, 3.0);
    EXPECT_LT(err_on, 1.0);
    // Its C/N0 is a LOS one (the scene traces it LOS), so the residual alone moves the mass:
    // from the floor's share to a large part of it.
    EXPECT_LT(r_off.sats[worst].prob_blocked, 0.1);
    EXPECT_GT(r_on.sats[worst].prob_blocked, 0.3);
    // The protection level still covers what is left.
    EXPECT_LT(err_on, r_on.solutions[UT_MODE_PROBABILISTIC].utpl_3d_m);
}

TEST(Evidence, EnumerationAgreesWithClosedFormWithEvidenceOn) {
    Scene sc;
    sc.lateral_offset_m = 1.0;
    const std::vector<SynthSat> sky = ut_test::robust_sky(sc, 5, 3, 2, 1, false);
    ut_epoch e;
    ut_test::make_epoch(sc, sky, &e);
    const double cn0s[] = {47.0, 41.0, 36.0};
    for (size_t i = 0; i < e.num_satellites; ++i) e.sats[i].cn0_dbhz = cn0s[i % 3];
    ut_solver_config c = ut_solver_config_default();
    c.ramp_width_los_deg = c.ramp_width_reflection_deg = 12.0;
    c.modes = UT_MODE_BIT(UT_MODE_PROBABILISTIC);
    SolverPtr closed = make_solver(c);
    c.mixture = UT_MIXTURE_ENUMERATION;
    c.prune_weight = 0.0;
    SolverPtr enumer = make_solver(c);
    ut_result a, b;
    ASSERT_EQ(ut_solve(closed.get(), &e, &a), UT_OK);
    ASSERT_EQ(ut_solve(enumer.get(), &e, &b), UT_OK);
    EXPECT_GT(b.hypotheses_evaluated, 3u);
    const ut_solution &pa = a.solutions[UT_MODE_PROBABILISTIC], &pb = b.solutions[UT_MODE_PROBABILISTIC];
    EXPECT_LT((position(pa) - position(pb)).norm(), 0.02 * pa.utpl_3d_m);
    EXPECT_NEAR(pa.utpl_3d_m, pb.utpl_3d_m, 0.1 * pa.utpl_3d_m);
}

TEST(Evidence, LogLikelihoodOfAnExactFitIsTheNormalisation) {
    Scene sc;
    sc.walls = {8.0, 10.0, 3.0, 3.0};
    const std::vector<SynthSat> sky = open_sky();
    ut_epoch e;
    const ut_test::SynthTruth t = ut_test::make_epoch(sc, sky, &e);
    ut_solver_config c = ut_solver_config_default();
    c.modes = UT_MODE_BIT(UT_MODE_STANDARD);
    c.elevation_mask_deg = 0.0;
    SolverPtr s = make_solver(c);
    ut_result r;
    ASSERT_EQ(ut_solve(s.get(), &e, &r), UT_OK);
    double expected = 0.0;
    for (double sigma : t.sigma_m) expected += -0.5 * std::log(2.0 * ut_test::kPiT * sigma * sigma);
    EXPECT_NEAR(r.solutions[UT_MODE_STANDARD].log_likelihood, expected, 1e-6);
    // A 10 m error on one satellite lowers it by at least (10 m)^2 / 2 sigma^2 times the
    // share of the error the fit cannot absorb: simply, it must drop.
    e.sats[0].pseudorange_m += 10.0;
    ASSERT_EQ(ut_solve(s.get(), &e, &r), UT_OK);
    EXPECT_LT(r.solutions[UT_MODE_STANDARD].log_likelihood, expected - 1.0);
    EXPECT_TRUE(std::isnan(r.solutions[UT_MODE_PROBABILISTIC].log_likelihood));
}

}  // namespace
