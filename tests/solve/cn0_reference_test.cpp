// The LOS C/N0 reference the solver learns across epochs (ut.h "Evidence carried across
// epochs"): a receiver whose C/N0 sits 12 dB below the configured curve converges to its
// own level; the prior alone cannot call a satellite NLOS (against the hand-worked
// posterior); reset; seed from a profile, and a profile refused.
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

constexpr double kReceiverZenithDbhz = 35.0;  // 12 dB below the default curve's 47
constexpr double kTolLevelDb = 1.0;           // 0.5 dB bins, and the shrinkage towards the prior

Scene low_receiver_scene() {
    Scene sc;
    sc.cn0_los_zenith_dbhz = kReceiverZenithDbhz;
    return sc;
}

std::vector<SynthSat> sky(const Scene &sc) {
    return ut_test::robust_sky(sc, 7, 2, 1, 1, false);
}

// Solves `epochs` epochs at 1 Hz (the same sky: a receiver parked in the street).
void drive(ut_solver *s, ut_epoch *e, int epochs, ut_result *r) {
    const double t0 = e->tow_s;
    for (int k = 0; k < epochs; ++k) {
        e->tow_s = t0 + k;
        ut_solve(s, e, r);  // LOS-only may lack satellites where the evidence excludes them
        ASSERT_EQ(r->solutions[UT_MODE_PROBABILISTIC].status, UT_OK) << "epoch " << k;
    }
}

double mean_los_p0(const ut_result &r, const ut_test::SynthTruth &truth) {
    double sum = 0.0;
    int n = 0;
    for (size_t i = 0; i < r.num_satellites; ++i)
        if (truth.state[i] == 0) sum += r.sats[i].prob_los, ++n;
    return n ? sum / n : NAN;
}

TEST(Cn0Reference, ReceiverTwelveDbBelowConvergesToItsLevel) {
    const Scene sc = low_receiver_scene();
    static ut_epoch e;
    static ut_result r;
    const ut_test::SynthTruth truth = ut_test::make_epoch(sc, sky(sc), &e);
    const ut_solver_config c = ut_solver_config_default();
    ut_solver_config fixed = c;
    fixed.cn0_reference_learned = 0;
    SolverPtr learned = make_solver(c), fixed_s = make_solver(fixed);

    // Before any data: exactly the prior curve.
    ut_cn0_reference p;
    ASSERT_EQ(ut_solver_cn0_reference_get(learned.get(), &p), UT_OK);
    for (int b = 0; b < UT_CN0_REF_NUM_BANDS; ++b) {
        EXPECT_EQ(p.los_zenith_dbhz[UT_CONSTELLATION_GPS][b], c.cn0_los_zenith_dbhz);
        EXPECT_EQ(p.weight[UT_CONSTELLATION_GPS][b], 0.0);
    }

    drive(learned.get(), &e, 300, &r);
    ASSERT_EQ(ut_solver_cn0_reference_get(learned.get(), &p), UT_OK);
    int bands_with_data = 0;
    for (int b = 0; b < UT_CN0_REF_NUM_BANDS; ++b) {
        // Bands without a LOS satellite take their constellation's level.
        EXPECT_NEAR(p.los_zenith_dbhz[UT_CONSTELLATION_GPS][b], kReceiverZenithDbhz, kTolLevelDb) << "band " << b;
        if (p.weight[UT_CONSTELLATION_GPS][b] > 10.0) ++bands_with_data;
        EXPECT_GT(p.confidence[UT_CONSTELLATION_GPS][b], 0.5);
        EXPECT_LT(p.confidence[UT_CONSTELLATION_GPS][b], 1.0);
    }
    EXPECT_GE(bands_with_data, 2);
    // Per satellite: the reference at its elevation, the receiver's own curve.
    for (size_t i = 0; i < r.num_satellites; ++i) {
        const double fall = 1.0 - std::sin(sky(sc)[i].el_deg * ut_test::kDeg);
        EXPECT_NEAR(r.sats[i].cn0_los_reference_dbhz, kReceiverZenithDbhz - sc.cn0_los_rolloff_db * fall * fall,
                    kTolLevelDb + 0.3)  // + the rough fix's elevation, 0.1 deg off the truth's
            << "sat " << i;
    }
    const double p0_learned = mean_los_p0(r, truth);

    // The same drive against the fixed curve (the single-epoch behaviour) calls the LOS
    // satellites of this receiver NLOS far more often.
    static ut_result rf;
    drive(fixed_s.get(), &e, 3, &rf);
    const double p0_fixed = mean_los_p0(rf, truth);
    EXPECT_GT(p0_learned, 0.85);
    EXPECT_GT(p0_learned, p0_fixed + 0.15) << "fixed " << p0_fixed;
    ASSERT_EQ(ut_solver_cn0_reference_get(fixed_s.get(), &p), UT_OK);
    EXPECT_EQ(p.los_zenith_dbhz[UT_CONSTELLATION_GPS][0], c.cn0_los_zenith_dbhz);
}

// With no data, a satellite the geometry calls LOS (P0 = 1 - floor, the rest on BLOCKED)
// with an absurdly low C/N0: the likelihood ratio is held at cn0_prior_max_log_ratio, so
// P0 = (1 - f) e^-k / ((1 - f) e^-k + f), worked out here, not the fixed curve's near 0.
TEST(Cn0Reference, PriorCannotCallNlosByItself) {
    Scene sc;
    static ut_epoch e;
    const ut_test::SynthTruth truth = ut_test::make_epoch(sc, sky(sc), &e);
    for (size_t i = 0; i < e.num_satellites; ++i) e.sats[i].cn0_dbhz = 10.0;
    ut_solver_config c = ut_solver_config_default();
    c.residual_evidence = 0;  // the C/N0 alone on the prior
    c.modes = UT_MODE_BIT(UT_MODE_PROBABILISTIC);
    c.ramp_width_los_deg = 0.5;
    ut_solver_config fixed = c;
    fixed.cn0_reference_learned = 0;
    SolverPtr s = make_solver(c), sf = make_solver(fixed);
    static ut_result r, rf;
    ASSERT_EQ(ut_solve(s.get(), &e, &r), UT_OK);
    ASSERT_EQ(ut_solve(sf.get(), &e, &rf), UT_OK);
    ASSERT_EQ(r.report_mode, UT_MODE_PROBABILISTIC);
    const double f = c.prior_floor, k = c.cn0_prior_max_log_ratio;
    const double expected = (1.0 - f) * std::exp(-k) / ((1.0 - f) * std::exp(-k) + f);
    // Satellites clear of the LOS boundary (by 1 degree) at the solution each solver reports:
    // there the geometry's prior is 1 - f, and only the C/N0 moves it.
    auto clear_los = [](const ut_result &res, size_t i) {
        const ut_sat_result &sr = res.sats[i];
        return sr.classification.path == UT_PATH_LOS && sr.classification.el_los_deg + 1.0 <= sr.elevation_deg;
    };
    int checked = 0, checked_fixed = 0;
    for (size_t i = 0; i < r.num_satellites; ++i) {
        if (clear_los(r, i)) {
            ++checked;
            EXPECT_NEAR(r.sats[i].prob_los, expected, 1e-9) << "sat " << i;
            EXPECT_GT(r.sats[i].prob_los, 0.5);
        }
        if (clear_los(rf, i)) {
            ++checked_fixed;
            // The fixed curve holds the ratio at 6 nats: 0.85 e^-6 / (0.85 e^-6 + 0.15) = 0.014.
            EXPECT_NEAR(rf.sats[i].prob_los, (1.0 - f) * std::exp(-6.0) / ((1.0 - f) * std::exp(-6.0) + f), 1e-9)
                << "sat " << i;
        }
    }
    EXPECT_GE(checked, 4);
    EXPECT_GE(checked_fixed, 4);
    (void)truth;
}

TEST(Cn0Reference, ResetReturnsToThePrior) {
    const Scene sc = low_receiver_scene();
    static ut_epoch e;
    static ut_result r, fresh_r;
    ut_test::make_epoch(sc, sky(sc), &e);
    const ut_solver_config c = ut_solver_config_default();
    SolverPtr s = make_solver(c), fresh = make_solver(c);
    drive(s.get(), &e, 120, &r);
    ut_cn0_reference p;
    ASSERT_EQ(ut_solver_cn0_reference_get(s.get(), &p), UT_OK);
    ASSERT_GT(std::fabs(p.los_zenith_dbhz[UT_CONSTELLATION_GPS][3] - c.cn0_los_zenith_dbhz), 5.0);
    ASSERT_EQ(ut_solver_reset_evidence(s.get()), UT_OK);
    ASSERT_EQ(ut_solver_cn0_reference_get(s.get(), &p), UT_OK);
    for (int con = 0; con < UT_NUM_CONSTELLATIONS; ++con)
        for (int b = 0; b < UT_CN0_REF_NUM_BANDS; ++b) {
            EXPECT_EQ(p.los_zenith_dbhz[con][b], c.cn0_los_zenith_dbhz);
            EXPECT_EQ(p.weight[con][b], 0.0);
            EXPECT_EQ(p.confidence[con][b], 0.0);
        }
    // The next epoch is solved as the first of a drive: as a fresh solver solves it.
    e.tow_s += 1.0;
    ASSERT_EQ(ut_solve(s.get(), &e, &r), UT_OK);
    ASSERT_EQ(ut_solve(fresh.get(), &e, &fresh_r), UT_OK);
    for (int m = 0; m < UT_NUM_MODES; ++m)
        for (int a = 0; a < 3; ++a) EXPECT_EQ(r.solutions[m].ecef_m[a], fresh_r.solutions[m].ecef_m[a]);
    for (size_t i = 0; i < r.num_satellites; ++i) EXPECT_EQ(r.sats[i].prob_los, fresh_r.sats[i].prob_los);
    EXPECT_EQ(ut_solver_reset_evidence(nullptr), UT_ERR_NULL_ARGUMENT);
}

TEST(Cn0Reference, SeedFromAProfile) {
    const Scene sc = low_receiver_scene();
    static ut_epoch e;
    static ut_result seeded_r, learned_r;
    const ut_test::SynthTruth truth = ut_test::make_epoch(sc, sky(sc), &e);
    const ut_solver_config c = ut_solver_config_default();
    SolverPtr seeded = make_solver(c), learned = make_solver(c);
    ut_cn0_reference p = {};
    for (int b = 0; b < UT_CN0_REF_NUM_BANDS; ++b) {
        p.los_zenith_dbhz[UT_CONSTELLATION_GPS][b] = kReceiverZenithDbhz;
        p.weight[UT_CONSTELLATION_GPS][b] = 1000.0;
    }
    ASSERT_EQ(ut_solver_cn0_reference_seed(seeded.get(), &p), UT_OK);
    ut_cn0_reference got;
    ASSERT_EQ(ut_solver_cn0_reference_get(seeded.get(), &got), UT_OK);
    for (int b = 0; b < UT_CN0_REF_NUM_BANDS; ++b) {
        EXPECT_NEAR(got.los_zenith_dbhz[UT_CONSTELLATION_GPS][b], kReceiverZenithDbhz, 0.5) << "band " << b;
        EXPECT_EQ(got.weight[UT_CONSTELLATION_GPS][b], 1000.0);
    }
    // Seeded, the first epoch already sees the LOS satellites as a learned solver does
    // after minutes, and not as an unseeded one does at its first epoch.
    drive(learned.get(), &e, 300, &learned_r);
    ASSERT_EQ(ut_solve(seeded.get(), &e, &seeded_r), UT_OK);
    EXPECT_NEAR(mean_los_p0(seeded_r, truth), mean_los_p0(learned_r, truth), 0.05);

    // Refused profiles leave the reference as it was.
    ut_cn0_reference bad = p;
    bad.weight[UT_CONSTELLATION_GALILEO][2] = -1.0;
    EXPECT_EQ(ut_solver_cn0_reference_seed(seeded.get(), &bad), UT_ERR_INVALID_CONFIG);
    bad = p;
    bad.los_zenith_dbhz[UT_CONSTELLATION_GPS][1] = NAN;
    EXPECT_EQ(ut_solver_cn0_reference_seed(seeded.get(), &bad), UT_ERR_INVALID_CONFIG);
    bad = p;
    bad.los_zenith_dbhz[UT_CONSTELLATION_GPS][1] = 95.0;
    EXPECT_EQ(ut_solver_cn0_reference_seed(seeded.get(), &bad), UT_ERR_INVALID_CONFIG);
    bad = p;
    bad.weight[UT_CONSTELLATION_BEIDOU][0] = INFINITY;
    EXPECT_EQ(ut_solver_cn0_reference_seed(seeded.get(), &bad), UT_ERR_INVALID_CONFIG);
    ut_cn0_reference after;
    ASSERT_EQ(ut_solver_cn0_reference_get(seeded.get(), &after), UT_OK);
    EXPECT_EQ(after.los_zenith_dbhz[UT_CONSTELLATION_GPS][3], got.los_zenith_dbhz[UT_CONSTELLATION_GPS][3]);
    EXPECT_EQ(ut_solver_cn0_reference_seed(nullptr, &p), UT_ERR_NULL_ARGUMENT);
    EXPECT_EQ(ut_solver_cn0_reference_seed(seeded.get(), nullptr), UT_ERR_NULL_ARGUMENT);
    EXPECT_EQ(ut_solver_cn0_reference_get(nullptr, &after), UT_ERR_NULL_ARGUMENT);
    EXPECT_EQ(ut_solver_cn0_reference_get(seeded.get(), nullptr), UT_ERR_NULL_ARGUMENT);
}

TEST(Cn0Reference, ConfigurationRangesAreChecked) {
    struct Bad {
        const char *what;
        void (*apply)(ut_solver_config *);
    };
    const Bad bad[] = {
        {"prior weight 0", [](ut_solver_config *c) { c->cn0_ref_prior_weight = 0.0; }},
        {"quantile 1", [](ut_solver_config *c) { c->cn0_ref_quantile = 1.0; }},
        {"time constant NaN", [](ut_solver_config *c) { c->cn0_ref_time_constant_s = NAN; }},
        {"threshold 0", [](ut_solver_config *c) { c->cn0_ref_los_threshold = 0.0; }},
        {"prior cap 7", [](ut_solver_config *c) { c->cn0_prior_max_log_ratio = 7.0; }},
        {"persistence 1", [](ut_solver_config *c) { c->persistence_weight = 1.0; }},
        {"persistence tau 0", [](ut_solver_config *c) { c->persistence_time_constant_s = 0.0; }},
        {"gap -1", [](ut_solver_config *c) { c->persistence_max_gap_s = -1.0; }},
        {"turn 91", [](ut_solver_config *c) { c->persistence_max_turn_deg = 91.0; }},
    };
    for (const Bad &b : bad) {
        ut_solver_config c = ut_solver_config_default();
        b.apply(&c);
        ut_solver *s = nullptr;
        EXPECT_EQ(ut_solver_create(&c, nullptr, &s), UT_ERR_INVALID_CONFIG) << b.what;
        EXPECT_EQ(s, nullptr);
    }
}

}  // namespace
