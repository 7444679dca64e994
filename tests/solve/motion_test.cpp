// Motion and carrier smoothing (ut.h "Motion and carrier smoothing"): the velocity from
// pseudorange rates against the velocity the test built the rates from; a faulty rate left
// out; the prediction against the solution moved by hand; the Hatch filter against the raw
// code (less noise, the same answer after every kind of restart); the epoch's motion part
// validated, and ignored when an older caller's epoch has none.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "solve/solver_fixture.hpp"
#include "solve/synthetic.hpp"
#include "urbantrench/ut.h"

namespace {

using ut_test::make_solver;
using ut_test::Scene;
using ut_test::SolverPtr;

// An open street: facades lower than the antenna, every satellite LOS.
Scene open_scene() {
    Scene sc;
    sc.walls = {15.0, 15.0, 0.0, 0.0};
    return sc;
}

// Ten satellites spread over the sky, two constellations.
std::vector<ut_test::SynthSat> open_sky() {
    const double el[10] = {15, 62, 25, 48, 35, 80, 20, 55, 40, 70};
    std::vector<ut_test::SynthSat> out;
    for (int i = 0; i < 10; ++i)
        out.push_back({i % 3 == 2 ? UT_CONSTELLATION_GALILEO : UT_CONSTELLATION_GPS, i + 1, 17.0 + 36.0 * i, el[i]});
    return out;
}

const Eigen::Vector3d kVelocityEnu(8.0, -6.0, 0.2);  // m/s
constexpr double kDriftMps = 55.0;

struct Drive {
    Scene sc = open_scene();
    std::vector<ut_test::SynthSat> sky;
    ut_test::SynthTruth truth;
    Eigen::Vector3d v_ecef;
    std::vector<Eigen::Vector3d> sat_v;
};

// Fills e (a fresh epoch) and its rates: rate_i = u_i . (v_sat - v) + drift + noise.
void build(Drive *d, ut_epoch *e, bool with_noise = true) {
    d->sky = open_sky();
    d->truth = ut_test::make_epoch(d->sc, d->sky, e);
    d->v_ecef = ut_test::enu_basis(d->sc.lat_deg, d->sc.lon_deg).transpose() * kVelocityEnu;
    d->sat_v.clear();
    for (size_t i = 0; i < d->sky.size(); ++i) {
        const double k = static_cast<double>(i);
        Eigen::Vector3d v(std::sin(1.1 * k + 0.3), std::cos(1.7 * k), 0.4 * std::sin(0.7 * k + 1.0));
        v = 3000.0 * v.normalized();
        d->sat_v.push_back(v);
        ut_satellite_motion &m = e->motion[i];
        m.flags = UT_MOTION_RANGE_RATE;
        for (int a = 0; a < 3; ++a) m.sat_velocity_ecef_mps[a] = v(a);
        const double noise = with_noise ? 0.03 * std::sin(2.3 * k + 0.5) : 0.0;
        m.pseudorange_rate_mps = d->truth.u[i].dot(v - d->v_ecef) + kDriftMps + noise;
    }
}

Eigen::Vector3d velocity_of(const ut_result &r) {
    return {r.velocity_enu_mps[0], r.velocity_enu_mps[1], r.velocity_enu_mps[2]};
}

TEST(Velocity, FromRatesMatchesTheVelocityTheyWereMadeFrom) {
    Drive d;
    static ut_epoch e;
    static ut_result r;
    build(&d, &e);
    SolverPtr s = make_solver(ut_solver_config_default());
    ASSERT_EQ(ut_solve(s.get(), &e, &r), UT_OK);
    EXPECT_LT((velocity_of(r) - kVelocityEnu).norm(), 0.05) << velocity_of(r).transpose();
    EXPECT_GT(r.velocity_sigma_h_mps, 0.0);
    EXPECT_LT(r.velocity_sigma_h_mps, 0.5);
}

TEST(Velocity, AFaultyRateIsLeftOut) {
    Drive d;
    static ut_epoch e;
    static ut_result r;
    build(&d, &e);
    e.motion[4].pseudorange_rate_mps += 15.0;  // a reflected signal's Doppler, say
    SolverPtr s = make_solver(ut_solver_config_default());
    ASSERT_EQ(ut_solve(s.get(), &e, &r), UT_OK);
    EXPECT_LT((velocity_of(r) - kVelocityEnu).norm(), 0.05) << velocity_of(r).transpose();
}

TEST(Velocity, NaNWithoutEnoughRatesOrWhenSwitchedOff) {
    Drive d;
    static ut_epoch e;
    static ut_result r;
    build(&d, &e);
    for (size_t i = 4; i < e.num_satellites; ++i) e.motion[i].flags = 0;  // four rates: no redundancy
    SolverPtr s = make_solver(ut_solver_config_default());
    ASSERT_EQ(ut_solve(s.get(), &e, &r), UT_OK);
    for (double v : r.velocity_enu_mps) EXPECT_TRUE(std::isnan(v));
    EXPECT_TRUE(std::isnan(r.velocity_sigma_h_mps));

    build(&d, &e);
    ut_solver_config off = ut_solver_config_default();
    off.velocity_estimation = 0;
    SolverPtr s_off = make_solver(off);
    ASSERT_EQ(ut_solve(s_off.get(), &e, &r), UT_OK);
    for (double v : r.velocity_enu_mps) EXPECT_TRUE(std::isnan(v));
}

TEST(Velocity, AnOlderCallersEpochHasNoMotionPart) {
    Drive d;
    static ut_epoch e, plain;
    static ut_result r, r_plain;
    build(&d, &e);
    plain = e;
    std::memset(plain.motion, 0, sizeof plain.motion);
    // A version-1 caller's struct ends before motion[]: whatever lies there is not read.
    std::memset(e.motion, 0xA5, sizeof e.motion);
    e.struct_size = UT_EPOCH_SIZE_V1;
    SolverPtr s = make_solver(ut_solver_config_default()), s_plain = make_solver(ut_solver_config_default());
    ASSERT_EQ(ut_solve(s.get(), &e, &r), UT_OK);
    ASSERT_EQ(ut_solve(s_plain.get(), &plain, &r_plain), UT_OK);
    for (double v : r.velocity_enu_mps) EXPECT_TRUE(std::isnan(v));
    for (int m = 0; m < UT_NUM_MODES; ++m)
        for (int k = 0; k < 3; ++k) EXPECT_EQ(r.solutions[m].ecef_m[k], r_plain.solutions[m].ecef_m[k]);
    // The same bytes from a version-2 caller are refused (unknown flags).
    e.struct_size = sizeof e;
    EXPECT_EQ(ut_solve(s.get(), &e, &r), UT_ERR_STRUCT_VERSION);
}

TEST(Velocity, MotionPartValidated) {
    Drive d;
    static ut_epoch e;
    static ut_result r;
    SolverPtr s = make_solver(ut_solver_config_default());
    build(&d, &e);
    e.motion[2].flags |= 8u;
    EXPECT_EQ(ut_solve(s.get(), &e, &r), UT_ERR_STRUCT_VERSION);
    build(&d, &e);
    e.motion[2].reserved0 = 1;
    EXPECT_EQ(ut_solve(s.get(), &e, &r), UT_ERR_STRUCT_VERSION);
    build(&d, &e);
    e.motion[2].reserved[1] = 1.0;
    EXPECT_EQ(ut_solve(s.get(), &e, &r), UT_ERR_STRUCT_VERSION);
    build(&d, &e);
    e.motion[2].pseudorange_rate_mps = NAN;
    EXPECT_EQ(ut_solve(s.get(), &e, &r), UT_ERR_NOT_FINITE);
    build(&d, &e);
    e.motion[2].sat_velocity_ecef_mps[1] = INFINITY;
    EXPECT_EQ(ut_solve(s.get(), &e, &r), UT_ERR_NOT_FINITE);
    build(&d, &e);
    e.motion[2].flags = UT_MOTION_CARRIER;
    e.motion[2].carrier_range_m = NAN;
    EXPECT_EQ(ut_solve(s.get(), &e, &r), UT_ERR_NOT_FINITE);
    // A value whose flag is clear is not read.
    build(&d, &e);
    e.motion[2].flags = 0;
    e.motion[2].pseudorange_rate_mps = NAN;
    e.motion[2].carrier_range_m = NAN;
    EXPECT_EQ(ut_solve(s.get(), &e, &r), UT_OK);
    // An implausible rate is not used (and does not spoil the others).
    build(&d, &e);
    e.motion[2].pseudorange_rate_mps = 1e200;
    EXPECT_EQ(ut_solve(s.get(), &e, &r), UT_OK);
    EXPECT_LT((velocity_of(r) - kVelocityEnu).norm(), 0.1);
}

TEST(Prediction, TheSolutionMovedByItsVelocity) {
    Drive d;
    static ut_epoch e;
    static ut_result r;
    build(&d, &e);
    SolverPtr s = make_solver(ut_solver_config_default());
    ut_prediction p;
    EXPECT_EQ(ut_solver_predict(s.get(), e.gps_week, e.tow_s, &p), UT_ERR_NO_SOLUTION_YET);
    ASSERT_EQ(ut_solve(s.get(), &e, &r), UT_OK);
    ASSERT_EQ(r.report_mode, UT_MODE_PROBABILISTIC);
    const ut_solution &sol = r.solutions[r.report_mode];
    const Eigen::Vector3d x(sol.ecef_m[0], sol.ecef_m[1], sol.ecef_m[2]);
    const Eigen::Matrix3d enu = ut_test::enu_basis(sol.lat_deg, sol.lon_deg);
    const Eigen::Vector3d v = enu.transpose() * velocity_of(r);

    double last_sigma = 0.0;
    for (double dt : {0.0, 0.5, 2.0, 5.0}) {
        ASSERT_EQ(ut_solver_predict(s.get(), e.gps_week, e.tow_s + dt, &p), UT_OK);
        EXPECT_EQ(p.age_s, dt);
        EXPECT_EQ(p.from_mode, UT_MODE_PROBABILISTIC);
        EXPECT_EQ(p.has_velocity, 1);
        const Eigen::Vector3d got = ut_test::llh_to_ecef(p.lat_deg, p.lon_deg, p.height_m);
        EXPECT_LT((got - (x + dt * v)).norm(), 0.02) << "dt " << dt;
        EXPECT_GT(p.sigma_h_m, last_sigma) << "dt " << dt;  // grows with the time ahead
        last_sigma = p.sigma_h_m;
        if (dt <= 0.5) {
            const double heading = std::atan2(kVelocityEnu.x(), kVelocityEnu.y()) / ut_test::kDeg;  // 126.9
            EXPECT_NEAR(p.heading_deg, heading, 0.5);
            EXPECT_GT(p.heading_sigma_deg, 0.0);
            EXPECT_LT(p.heading_sigma_deg, 10.0);
        } else if (dt == 5.0) {  // 2 m/s^2 over 5 s: 10 m/s of speed is not 3 sigma above zero
            EXPECT_TRUE(std::isnan(p.heading_deg));
        }
    }
    // At dt = 0 the sigma is the solution's own.
    ASSERT_EQ(ut_solver_predict(s.get(), e.gps_week, e.tow_s, &p), UT_OK);
    EXPECT_NEAR(p.sigma_h_m, std::sqrt(sol.cov_enu_m2[0][0] + sol.cov_enu_m2[1][1]), 1e-6);

    EXPECT_EQ(ut_solver_predict(s.get(), e.gps_week, e.tow_s - 0.1, &p), UT_ERR_TIME_OUT_OF_RANGE);
    EXPECT_EQ(ut_solver_predict(s.get(), -1, e.tow_s, &p), UT_ERR_TIME_OUT_OF_RANGE);
    EXPECT_EQ(ut_solver_predict(s.get(), e.gps_week, NAN, &p), UT_ERR_NOT_FINITE);
    EXPECT_EQ(ut_solver_predict(nullptr, e.gps_week, e.tow_s, &p), UT_ERR_NULL_ARGUMENT);
    EXPECT_EQ(ut_solver_predict(s.get(), e.gps_week, e.tow_s, nullptr), UT_ERR_NULL_ARGUMENT);
    ASSERT_EQ(ut_solver_reset_evidence(s.get()), UT_OK);
    EXPECT_EQ(ut_solver_predict(s.get(), e.gps_week, e.tow_s, &p), UT_ERR_NO_SOLUTION_YET);
}

TEST(Prediction, WithoutRatesThePositionIsHeldAndItsSigmaGrows) {
    Drive d;
    static ut_epoch e;
    static ut_result r;
    build(&d, &e);
    std::memset(e.motion, 0, sizeof e.motion);
    ut_solver_config c = ut_solver_config_default();
    c.prediction_accel_sigma_mps2 = 0.0;
    SolverPtr s = make_solver(c);
    ASSERT_EQ(ut_solve(s.get(), &e, &r), UT_OK);
    const ut_solution &sol = r.solutions[r.report_mode];
    ut_prediction p;
    ASSERT_EQ(ut_solver_predict(s.get(), e.gps_week, e.tow_s + 2.0, &p), UT_OK);
    EXPECT_EQ(p.has_velocity, 0);
    EXPECT_TRUE(std::isnan(p.heading_deg));
    EXPECT_TRUE(std::isnan(p.velocity_enu_mps[0]));
    EXPECT_NEAR(p.lat_deg, sol.lat_deg, 1e-12);
    EXPECT_NEAR(p.lon_deg, sol.lon_deg, 1e-12);
    // Horizontal: the solution's variance plus (2 s x 15 m/s)^2 on each of east and north.
    const double expected = std::sqrt(sol.cov_enu_m2[0][0] + sol.cov_enu_m2[1][1] + 2.0 * 30.0 * 30.0);
    EXPECT_NEAR(p.sigma_h_m, expected, 1e-6);
    EXPECT_NEAR(p.sigma_v_m, std::sqrt(sol.cov_enu_m2[2][2]), 1e-6);
}

// A parked receiver whose code carries a few metres of noise that changes every epoch,
// and whose carrier is exact (range + a constant).
constexpr int kEpochs = 40;

double code_noise_m(int epoch, size_t sat) {
    const double k = epoch, i = static_cast<double>(sat);
    return 3.0 * std::sin(1.7 * k + 2.1 * i) + 1.5 * std::cos(0.9 * k * (i + 1.0) + 0.4);
}

struct Parked {
    Scene sc = open_scene();
    std::vector<ut_test::SynthSat> sky;
    ut_test::SynthTruth truth;
    ut_epoch base;
};

void park(Parked *p) {
    p->sky = open_sky();
    p->truth = ut_test::make_epoch(p->sc, p->sky, &p->base);
}

void epoch_at(const Parked &p, int k, ut_epoch *e) {
    *e = p.base;
    e->tow_s = p.base.tow_s + k;
    for (size_t i = 0; i < e->num_satellites; ++i) {
        e->motion[i].flags = UT_MOTION_CARRIER;
        e->motion[i].carrier_range_m = p.base.sats[i].pseudorange_m + 1000.0 * static_cast<double>(i + 1);
        e->sats[i].pseudorange_m += code_noise_m(k, i);
    }
}

double horizontal_error_m(const ut_solution &sol, const Parked &p) {
    const Eigen::Vector3d d = ut_test::enu_basis(p.sc.lat_deg, p.sc.lon_deg) * (ut_test::position(sol) - p.truth.ecef);
    return std::hypot(d.x(), d.y());
}

ut_solver_config smoothing(bool on) {
    ut_solver_config c = ut_solver_config_default();
    c.carrier_smoothing = on ? 1 : 0;
    return c;
}

TEST(CarrierSmoothing, LessNoiseThanTheRawCode) {
    Parked p;
    park(&p);
    static ut_epoch e;
    static ut_result r, raw;
    SolverPtr s = make_solver(smoothing(true)), s_raw = make_solver(smoothing(false));
    double sum = 0.0, sum_raw = 0.0;
    for (int k = 0; k < kEpochs; ++k) {
        epoch_at(p, k, &e);
        ASSERT_EQ(ut_solve(s.get(), &e, &r), UT_OK) << k;
        ASSERT_EQ(ut_solve(s_raw.get(), &e, &raw), UT_OK) << k;
        if (k == 0) {  // nothing to smooth with yet: the raw code
            EXPECT_EQ(r.solutions[UT_MODE_STANDARD].ecef_m[0], raw.solutions[UT_MODE_STANDARD].ecef_m[0]);
        }
        if (k < kEpochs / 2) continue;
        for (int m : {UT_MODE_STANDARD, UT_MODE_PROBABILISTIC}) {
            sum += std::pow(horizontal_error_m(r.solutions[m], p), 2);
            sum_raw += std::pow(horizontal_error_m(raw.solutions[m], p), 2);
        }
    }
    EXPECT_LT(std::sqrt(sum), 0.35 * std::sqrt(sum_raw)) << std::sqrt(sum) << " against " << std::sqrt(sum_raw);
}

// After a restart (flagged reset, a gap, or every satellite's undeclared slip) the ranges are
// the raw code again: the standard solution, which reads no other evidence, is the raw one.
TEST(CarrierSmoothing, RestartsGiveTheRawCodeBack) {
    Parked p;
    park(&p);
    static ut_epoch e;
    static ut_result r, raw;
    for (int kind = 0; kind < 3; ++kind) {
        SolverPtr s = make_solver(smoothing(true)), s_raw = make_solver(smoothing(false));
        const int restart = 25;
        for (int k = 0; k <= restart + 3; ++k) {
            if (kind == 1 && k > restart - 3 && k < restart) continue;  // a 3 s gap (> 1.5 s)
            epoch_at(p, k, &e);
            if (k >= restart && kind == 2)  // a slip of 500 m on every carrier, not declared
                for (size_t i = 0; i < e.num_satellites; ++i) e.motion[i].carrier_range_m += 500.0;
            if (k == restart && kind == 0)
                for (size_t i = 0; i < e.num_satellites; ++i) e.motion[i].flags |= UT_MOTION_CARRIER_RESET;
            ASSERT_EQ(ut_solve(s.get(), &e, &r), UT_OK) << kind << " " << k;
            ASSERT_EQ(ut_solve(s_raw.get(), &e, &raw), UT_OK);
            const ut_solution &a = r.solutions[UT_MODE_STANDARD], &b = raw.solutions[UT_MODE_STANDARD];
            if (k == restart) {
                for (int c = 0; c < 3; ++c) EXPECT_EQ(a.ecef_m[c], b.ecef_m[c]) << "kind " << kind;
            } else if (k == restart - 1 && kind != 1) {
                EXPECT_NE(a.ecef_m[0], b.ecef_m[0]) << "kind " << kind << ": smoothing before the restart";
            }
            if (k >= restart) {
                EXPECT_LT(horizontal_error_m(a, p), 8.0) << "kind " << kind << " epoch " << k;
            }
        }
    }
}

TEST(CarrierSmoothing, OneSlippedCarrierRestartsOnlyItsSatellite) {
    Parked p;
    park(&p);
    static ut_epoch e;
    static ut_result r;
    SolverPtr s = make_solver(smoothing(true));
    for (int k = 0; k < 30; ++k) {
        epoch_at(p, k, &e);
        if (k >= 20) e.motion[3].carrier_range_m += 500.0;  // undeclared
        ASSERT_EQ(ut_solve(s.get(), &e, &r), UT_OK);
        if (k >= 20) {
            // Without the slip test its code would be pulled ~500 m off.
            EXPECT_LT(horizontal_error_m(r.solutions[UT_MODE_STANDARD], p), 5.0) << k;
            EXPECT_LT(horizontal_error_m(r.solutions[UT_MODE_PROBABILISTIC], p), 5.0) << k;
        }
    }
}

TEST(CarrierSmoothing, TheSameEpochSolvedAgainReadsTheSameState) {
    Parked p;
    park(&p);
    static ut_epoch e;
    static ut_result a, b;
    SolverPtr s = make_solver(smoothing(true));
    for (int k = 0; k < 10; ++k) {
        epoch_at(p, k, &e);
        ASSERT_EQ(ut_solve(s.get(), &e, &a), UT_OK);
        ASSERT_EQ(ut_solve(s.get(), &e, &b), UT_OK);
        for (int m = 0; m < UT_NUM_MODES; ++m)
            for (int c = 0; c < 3; ++c) EXPECT_EQ(a.solutions[m].ecef_m[c], b.solutions[m].ecef_m[c]) << k;
    }
}

}  // namespace
