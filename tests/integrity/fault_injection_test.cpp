// Faults injected into synthetic epochs, through ut_solve(): single and double range faults
// from 10 m to 10 km on LOS and on reflected satellites; the detection predicted from the
// test's own least squares, the right satellite excluded, the protection level above the
// error of every solution reported UT_OK; degenerate inputs as statuses.
#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "integrity/statistics.hpp"
#include "solve/solver_fixture.hpp"
#include "solve/synthetic.hpp"

namespace {

using ut_test::error_m;
using ut_test::make_solver;

ut_test::Scene open_sky() {
    ut_test::Scene sc;
    sc.walls = {15.0, 15.0, 0.0, 0.0};  // no facade: every satellite is LOS
    return sc;
}

// n satellites spread over the sky (every elevation band, golden-angle azimuths).
std::vector<ut_test::SynthSat> spread_sky(int n, bool two_constellations) {
    std::vector<ut_test::SynthSat> out;
    for (int i = 0; i < n; ++i) {
        const ut_constellation con =
            two_constellations && i % 3 == 2 ? UT_CONSTELLATION_GALILEO : UT_CONSTELLATION_GPS;
        out.push_back({con, i + 1, std::fmod(137.508 * i, 360.0), 12.0 + 70.0 * ((i * 7) % n) / n});
    }
    return out;
}

// Horizontal error of a solution against the truth.
double horizontal_error_m(const ut_solution &sol, const Eigen::Vector3d &truth, const ut_test::Scene &sc) {
    const Eigen::Vector3d d = ut_test::enu_basis(sc.lat_deg, sc.lon_deg) * (ut_test::position(sol) - truth);
    return std::hypot(d(0), d(1));
}

// w (1 - h_kk) of satellite k in the all-in-view weighted least squares: a fault f on it
// alone leaves the residual statistic at f^2 w (1 - h_kk) in a noise-free epoch.
double fault_sensitivity(const ut_test::SynthTruth &t, const std::vector<ut_test::SynthSat> &sky, int k) {
    const int n = static_cast<int>(sky.size());
    Eigen::MatrixXd h(n, 5);
    h.setZero();
    Eigen::VectorXd w(n);
    for (int i = 0; i < n; ++i) {
        h.block<1, 3>(i, 0) = -t.u[i].transpose();
        h(i, 3 + (sky[i].constellation == UT_CONSTELLATION_GPS ? 0 : 1)) = 1.0;
        w(i) = 1.0 / (t.sigma_m[i] * t.sigma_m[i]);
    }
    const Eigen::MatrixXd c = (h.transpose() * w.asDiagonal() * h).inverse();
    return w(k) * (1.0 - w(k) * h.row(k) * c * h.row(k).transpose());
}

TEST(FaultInjection, SingleFaultsAreDetectedAsPredictedAndExcluded) {
    const ut_test::Scene sc = open_sky();
    const std::vector<ut_test::SynthSat> sky = spread_sky(12, true);
    ASSERT_EQ(sky.size(), 12u);
    ut_solver_config c = ut_solver_config_default();
    c.modes = UT_MODE_BIT(UT_MODE_STANDARD);
    const double threshold = ut::integrity::chi2_upper_quantile(c.false_alarm_prob, 12 - 5);
    ut_test::SolverPtr s = make_solver(c);
    static ut_epoch e;
    static ut_result r;
    int detected = 0, undetected = 0;
    for (double fault_m : {10.0, 30.0, 100.0, 1000.0, 10000.0}) {
        for (int k = 0; k < 12; ++k) {
            const ut_test::SynthTruth t = ut_test::make_epoch(sc, sky, &e);
            e.sats[k].pseudorange_m += fault_m;
            ut_solve(s.get(), &e, &r);
            const ut_solution &sol = r.solutions[UT_MODE_STANDARD];
            const bool predicted = fault_m * fault_m * fault_sensitivity(t, sky, k) > threshold;
            if (predicted) {
                ++detected;
                ASSERT_EQ(sol.status, UT_OK) << fault_m << " m on " << k;
                EXPECT_EQ(r.sats[k].use[UT_MODE_STANDARD], UT_SAT_EXCLUDED_FDE) << fault_m << " m on " << k;
                EXPECT_EQ(sol.integrity.num_excluded, 1);
                EXPECT_LT(error_m(sol, t.ecef), 1e-3);
            } else {
                ++undetected;
                ASSERT_EQ(sol.status, UT_OK);
                EXPECT_EQ(sol.integrity.num_excluded, 0);
                // Undetected, the fault moved the solution by less than its threshold.
                EXPECT_LT(horizontal_error_m(sol, t.ecef, sc), sol.hpl_m) << fault_m << " m on " << k;
                EXPECT_LT(horizontal_error_m(sol, t.ecef, sc), sol.utpl_h_m);
            }
            EXPECT_EQ(sol.integrity.test_passed, 1);
        }
    }
    EXPECT_GT(detected, 30);  // the sizes above cover both sides of the threshold
    EXPECT_GT(undetected, 5);
}

TEST(FaultInjection, TwoFaultsAreBothExcluded) {
    const ut_test::Scene sc = open_sky();
    const std::vector<ut_test::SynthSat> sky = spread_sky(12, true);
    ut_solver_config c = ut_solver_config_default();
    c.modes = UT_MODE_BIT(UT_MODE_STANDARD);
    ut_test::SolverPtr s = make_solver(c);
    static ut_epoch e;
    static ut_result r;
    const ut_test::SynthTruth t = ut_test::make_epoch(sc, sky, &e);
    e.sats[2].pseudorange_m += 900.0;
    e.sats[7].pseudorange_m -= 2500.0;
    ut_solve(s.get(), &e, &r);
    const ut_solution &sol = r.solutions[UT_MODE_STANDARD];
    ASSERT_EQ(sol.status, UT_OK);
    EXPECT_EQ(sol.integrity.num_excluded, 2);
    EXPECT_EQ(r.sats[2].use[UT_MODE_STANDARD], UT_SAT_EXCLUDED_FDE);
    EXPECT_EQ(r.sats[7].use[UT_MODE_STANDARD], UT_SAT_EXCLUDED_FDE);
    EXPECT_LT(error_m(sol, t.ecef), 1e-3);
    // Allowed one exclusion only, the solution is not to be used, and says so.
    c.max_exclusions = 1;
    ut_test::SolverPtr one = make_solver(c);
    ut_solve(one.get(), &e, &r);
    EXPECT_EQ(r.solutions[UT_MODE_STANDARD].status, UT_ERR_INTEGRITY_FAILED);
    EXPECT_TRUE(std::isnan(r.solutions[UT_MODE_STANDARD].hpl_m));
    EXPECT_EQ(r.solutions[UT_MODE_STANDARD].integrity.test_passed, 0);
}

TEST(FaultInjection, AWrongOrbitOfKilometresIsCaught) {
    // What a navigation record read with a wrong field does: the satellite is kilometres
    // from where its range says.
    const ut_test::Scene sc = open_sky();
    const std::vector<ut_test::SynthSat> sky = spread_sky(10, false);
    ut_solver_config c = ut_solver_config_default();
    c.modes = UT_MODE_BIT(UT_MODE_STANDARD);
    ut_test::SolverPtr s = make_solver(c);
    static ut_epoch e;
    static ut_result r;
    for (double offset_m : {3e3, 3e5, 1.5e6}) {
        const ut_test::SynthTruth t = ut_test::make_epoch(sc, sky, &e);
        e.sats[4].sat_ecef_m[0] += offset_m;
        ut_solve(s.get(), &e, &r);
        const ut_solution &sol = r.solutions[UT_MODE_STANDARD];
        if (sol.status == UT_OK) {
            EXPECT_LT(error_m(sol, t.ecef), sol.hpl_m) << offset_m;
            EXPECT_LT(error_m(sol, t.ecef), 1.0) << offset_m;
        } else {
            EXPECT_NE(sol.status, UT_OK) << offset_m;
        }
    }
}

// Over BLOCKED sigmas from below the real drive's 16-84 % half-width (33.6 m,
// docs/calibration.md) to the default: with 33.6 m a 300 m fault on a reflected satellite
// once took the corrected mode 700 m off the street, the probabilistic mode started there,
// and its frozen-state iterations jumped across a facade and back until NOT_CONVERGED.
class FaultOnTrenchSky : public ::testing::TestWithParam<double> {};

TEST_P(FaultOnTrenchSky, TrenchModesExcludeAFaultOnAReflectedOrLosSatellite) {
    ut_test::Scene sc;
    sc.lateral_offset_m = 1.0;
    const std::vector<ut_test::SynthSat> sky = ut_test::robust_sky(sc, 9, 4, 1, 0, true);
    ut_solver_config c = ut_solver_config_default();
    c.blocked_extra_path_sigma_m = GetParam();
    ut_test::SolverPtr s = make_solver(c);
    static ut_epoch e;
    static ut_result r;
    for (int state : {0, 1}) {
        for (double fault_m : {300.0, 5000.0}) {
            ut_test::SynthTruth t = ut_test::make_epoch(sc, sky, &e);
            int k = -1;
            for (size_t i = 0; i < sky.size() && k < 0; ++i)
                if (t.state[i] == state) k = static_cast<int>(i);
            ASSERT_GE(k, 0);
            e.sats[k].pseudorange_m += fault_m;
            ut_solve(s.get(), &e, &r);
            for (int m : {UT_MODE_STANDARD, UT_MODE_CORRECTED, UT_MODE_PROBABILISTIC}) {
                const ut_solution &sol = r.solutions[m];
                if (sol.status != UT_OK) continue;
                const double err = horizontal_error_m(sol, t.ecef, sc);
                EXPECT_LT(err, sol.utpl_h_m) << "mode " << m << " state " << state << " fault " << fault_m;
                EXPECT_LT(err, sol.hpl_m) << "mode " << m << " state " << state << " fault " << fault_m;
            }
            // The probabilistic mode takes the fault out and keeps the rest of the sky. (The
            // corrected mode, whose evidence decides the states from the biased standard start,
            // may instead call good satellites BLOCKED: it is only held to its bound above.)
            const ut_solution &sol = r.solutions[UT_MODE_PROBABILISTIC];
            ASSERT_EQ(sol.status, UT_OK) << "state " << state << " fault " << fault_m;
            EXPECT_EQ(r.sats[k].use[UT_MODE_PROBABILISTIC], UT_SAT_EXCLUDED_FDE) << "state " << state;
            EXPECT_EQ(sol.integrity.num_excluded, 1);
            EXPECT_LT(error_m(sol, t.ecef), 0.5);
        }
    }
}

INSTANTIATE_TEST_SUITE_P(FaultInjection, FaultOnTrenchSky, ::testing::Values(25.0, 33.6, 40.0));

TEST(FaultInjection, FalseAlarmsStayNearTheirBudgetOnNoiseAlone) {
    const ut_test::Scene sc = open_sky();
    const std::vector<ut_test::SynthSat> sky = spread_sky(10, true);
    ut_solver_config c = ut_solver_config_default();
    c.modes = UT_MODE_BIT(UT_MODE_STANDARD);
    c.false_alarm_prob = 0.05;
    c.max_exclusions = 0;
    ut_test::SolverPtr s = make_solver(c);
    static ut_epoch e;
    static ut_result r;
    std::mt19937 rng(42);
    std::normal_distribution<double> n01(0.0, 1.0);
    const int trials = 2000;
    int alarms = 0, chi2_alarms = 0, bound_failures = 0;
    for (int trial = 0; trial < trials; ++trial) {
        const ut_test::SynthTruth t = ut_test::make_epoch(sc, sky, &e);
        for (size_t i = 0; i < sky.size(); ++i) e.sats[i].pseudorange_m += t.sigma_m[i] * n01(rng);
        ut_solve(s.get(), &e, &r);
        const ut_solution &sol = r.solutions[UT_MODE_STANDARD];
        if (sol.status == UT_ERR_INTEGRITY_FAILED) ++alarms;
        if (sol.integrity.test_statistic > sol.integrity.test_threshold) ++chi2_alarms;
        if (sol.status == UT_OK && horizontal_error_m(sol, t.ecef, sc) > sol.hpl_m) ++bound_failures;
    }
    // The residual test alone at its P_FA (binomial sd ~ 10 alarms in 2000); the separation
    // tests share another P_FA at most (their thresholds are Bonferroni bounds).
    EXPECT_NEAR(chi2_alarms, 0.05 * trials, 45);
    EXPECT_GE(alarms, chi2_alarms);
    EXPECT_LE(alarms, 0.1 * trials + 45);
    EXPECT_EQ(bound_failures, 0);
}

TEST(FaultInjection, DegenerateInputsAreStatusesNeverResults) {
    const ut_test::Scene sc = open_sky();
    const std::vector<ut_test::SynthSat> sky = spread_sky(9, true);
    ut_test::SolverPtr s = make_solver(ut_solver_config_default());
    static ut_epoch e;
    static ut_result r;
    ut_test::make_epoch(sc, sky, &e);
    e.sats[3].sigma_m = 1e155;
    EXPECT_EQ(ut_solve(s.get(), &e, &r), UT_ERR_SIGMA_OUT_OF_RANGE);
    for (int m = 0; m < UT_NUM_MODES; ++m) EXPECT_EQ(r.solutions[m].status, UT_ERR_SIGMA_OUT_OF_RANGE);
    e.sats[3].sigma_m = 1e-9;
    EXPECT_EQ(ut_solve(s.get(), &e, &r), UT_ERR_SIGMA_OUT_OF_RANGE);
    // Extreme but legal weights, near-coplanar skies, one satellite per clock: whatever
    // comes out UT_OK has a finite covariance and finite, positive protection levels.
    std::mt19937 rng(9);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    int ok = 0;
    for (int trial = 0; trial < 300; ++trial) {
        std::vector<ut_test::SynthSat> sats;
        const int n = 5 + trial % 6;
        for (int i = 0; i < n; ++i) {
            const double el = trial % 3 == 0 ? 30.0 + 0.01 * i : 5.0 + 80.0 * uni(rng);
            sats.push_back({static_cast<ut_constellation>(trial % 4 == 0 ? i % 5 : 0), i + 1, 360.0 * uni(rng), el});
        }
        ut_test::make_epoch(sc, sats, &e);
        for (int i = 0; i < n; ++i) {
            e.sats[i].sigma_m = std::pow(10.0, -3.0 + 8.0 * uni(rng));
            e.sats[i].pseudorange_m += 50.0 * (uni(rng) - 0.5);
        }
        ut_solve(s.get(), &e, &r);
        for (int m = 0; m < UT_NUM_MODES; ++m) {
            const ut_solution &sol = r.solutions[m];
            if (sol.status != UT_OK) continue;
            ++ok;
            for (int a = 0; a < 3; ++a)
                for (int b = 0; b < 3; ++b) EXPECT_TRUE(std::isfinite(sol.cov_enu_m2[a][b]));
            for (double pl : {sol.hpl_m, sol.vpl_m, sol.utpl_h_m, sol.utpl_v_m, sol.utpl_3d_m}) {
                EXPECT_TRUE(std::isfinite(pl));
                EXPECT_GT(pl, 0.0);
            }
        }
    }
    EXPECT_GT(ok, 100);
}

}  // namespace
