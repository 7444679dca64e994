// The solver on noise-free synthetic epochs: a known position, a known trench, extra paths
// from the independent wall ray trace (tests/common/wall_raytrace.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>

#include "solve/solver_fixture.hpp"
#include "solve/synthetic.hpp"
#include "urbantrench/ut.h"

namespace {

using ut_test::Scene;
using ut_test::SynthSat;

constexpr double kTolCorrectedM = 0.01;

using ut_test::error_m;
using ut_test::make_solver;
using ut_test::position;
using ut_test::SolverPtr;

// The standard solution's bias predicted by the test's own linear WLS at the truth: the
// extra paths mapped through K = (H^T W H)^-1 H^T W (one clock column per constellation).
Eigen::Vector3d predicted_standard_bias(const ut_test::SynthTruth &t, const std::vector<SynthSat> &sky,
                                        const std::vector<double> &range_error_m) {
    const int n = static_cast<int>(sky.size());
    Eigen::MatrixXd h = Eigen::MatrixXd::Zero(n, 3 + UT_NUM_CONSTELLATIONS);
    Eigen::VectorXd w(n), d(n);
    for (int i = 0; i < n; ++i) {
        h.block(i, 0, 1, 3) = -t.u[i].transpose();
        h(i, 3 + sky[i].constellation) = 1.0;
        w(i) = 1.0 / (t.sigma_m[i] * t.sigma_m[i]);
        d(i) = range_error_m[i];
    }
    // Drop the clock columns nobody uses.
    std::vector<int> cols;
    for (int c = 0; c < h.cols(); ++c)
        if (h.col(c).cwiseAbs().sum() > 0) cols.push_back(c);
    Eigen::MatrixXd hh(n, static_cast<int>(cols.size()));
    for (size_t k = 0; k < cols.size(); ++k) hh.col(static_cast<int>(k)) = h.col(cols[k]);
    const Eigen::MatrixXd n_mat = hh.transpose() * w.asDiagonal() * hh;
    const Eigen::VectorXd dx = n_mat.ldlt().solve(hh.transpose() * w.asDiagonal() * d);
    return dx.head<3>();
}

void expect_reflected_mix(const ut_test::SynthTruth &t, int min_one, int min_two) {
    int one = 0, two = 0;
    for (int s : t.state) one += s == 1, two += s == 2;
    ASSERT_GE(one, min_one) << "the synthetic sky lacks one-reflection satellites";
    ASSERT_GE(two, min_two) << "the synthetic sky lacks two-reflection satellites";
    int los = 0;
    for (int s : t.state) los += s == 0;
    ASSERT_GE(los, 6) << "the synthetic sky lacks LOS satellites";
}

class Synthetic : public ::testing::TestWithParam<double> {};

// Both state decisions: the trench geometry alone, and the evidence (the scene's C/N0 falls
// by 10 dB per bounce, so it agrees with the geometry here).
void check_corrected(double offset_m, ut_state_decision decision) {
    Scene sc;
    sc.lateral_offset_m = offset_m;
    const std::vector<SynthSat> sky = ut_test::robust_sky(sc, 7, 3, 2, 2, true);
    ut_epoch e;
    const ut_test::SynthTruth t = ut_test::make_epoch(sc, sky, &e);
    expect_reflected_mix(t, 3, 2);
    ut_solver_config c = ut_solver_config_default();
    c.antenna_height_m = sc.antenna_height_m;
    // Without the probabilistic mode the per-satellite report is at the corrected solution.
    c.modes = UT_MODE_BIT(UT_MODE_STANDARD) | UT_MODE_BIT(UT_MODE_LOS_ONLY) | UT_MODE_BIT(UT_MODE_CORRECTED);
    c.state_decision = decision;
    c.integrity_monitoring = 0;  // the standard bias as the geometry predicts it, nothing excluded
    // The scene's C/N0 follows the configured curve; a single epoch gives a learned reference
    // no data, and capped at 1 nat the C/N0 cannot steer the evidence decision from the
    // biased standard start.
    c.cn0_reference_learned = 0;
    SolverPtr s = make_solver(c);
    ut_result r;
    ASSERT_EQ(ut_solve(s.get(), &e, &r), UT_OK);

    const ut_solution &corr = r.solutions[UT_MODE_CORRECTED];
    ASSERT_EQ(corr.status, UT_OK);
    EXPECT_LT(error_m(corr, t.ecef), kTolCorrectedM);
    EXPECT_NEAR(corr.clock_m[UT_CONSTELLATION_GPS], sc.clock_m[UT_CONSTELLATION_GPS], kTolCorrectedM);
    EXPECT_NEAR(corr.clock_m[UT_CONSTELLATION_GALILEO], sc.clock_m[UT_CONSTELLATION_GALILEO], kTolCorrectedM);
    EXPECT_TRUE(std::isnan(corr.clock_m[UT_CONSTELLATION_BEIDOU]));

    // Every satellite's use follows the ray-traced state.
    for (size_t i = 0; i < sky.size(); ++i) {
        const int st = t.state[i];
        EXPECT_EQ(r.sats[i].classification.path, static_cast<ut_path>(st)) << "satellite " << i;
        EXPECT_EQ(r.sats[i].use[UT_MODE_CORRECTED],
                  st == 0 ? UT_SAT_USED : (st == 3 ? UT_SAT_EXCLUDED_BLOCKED : UT_SAT_USED_IMAGE));
        EXPECT_EQ(r.sats[i].use[UT_MODE_LOS_ONLY],
                  st == 0 ? UT_SAT_USED : (st == 3 ? UT_SAT_EXCLUDED_BLOCKED : UT_SAT_EXCLUDED_REFLECTED));
        if (st == 1 || st == 2) {
            EXPECT_NEAR(r.sats[i].classification.extra_path_m, t.extra_m[i], 1e-3);
            EXPECT_TRUE(r.sats[i].reflecting_facade.valid);
        }
    }

    // LOS-only: noise-free LOS satellites only, so exact too.
    ASSERT_EQ(r.solutions[UT_MODE_LOS_ONLY].status, UT_OK);
    EXPECT_LT(error_m(r.solutions[UT_MODE_LOS_ONLY], t.ecef), kTolCorrectedM);

    // Standard: biased by the extra paths (and the blocked satellites' error), as the
    // test's own WLS predicts to first order.
    std::vector<double> errors(sky.size());
    for (size_t i = 0; i < sky.size(); ++i) errors[i] = t.state[i] == 3 ? 37.0 : t.extra_m[i];
    const Eigen::Vector3d predicted = predicted_standard_bias(t, sky, errors);
    const ut_solution &std_sol = r.solutions[UT_MODE_STANDARD];
    ASSERT_EQ(std_sol.status, UT_OK);
    const Eigen::Vector3d bias = position(std_sol) - t.ecef;
    EXPECT_GT(bias.norm(), 2.0);
    EXPECT_LT((bias - predicted).norm(), 0.01)
        << "bias " << bias.transpose() << " predicted " << predicted.transpose();
}

TEST_P(Synthetic, CorrectedRecoversPositionAndStandardIsBiasedAsPredicted) {
    for (ut_state_decision d : {UT_DECISION_GEOMETRY, UT_DECISION_EVIDENCE}) {
        SCOPED_TRACE(d == UT_DECISION_GEOMETRY ? "geometry" : "evidence");
        check_corrected(GetParam(), d);
    }
}

INSTANTIATE_TEST_SUITE_P(LateralOffsets, Synthetic, ::testing::Values(0.0, 2.5, -3.0, 4.0));

TEST(Synthetic, SharpProbabilisticEqualsCorrected) {
    for (double offset : {0.0, -2.0, 3.5}) {
        Scene sc;
        sc.lateral_offset_m = offset;
        const std::vector<SynthSat> sky = ut_test::robust_sky(sc, 7, 3, 2, 0, false);
        ut_epoch e;
        const ut_test::SynthTruth t = ut_test::make_epoch(sc, sky, &e);
        expect_reflected_mix(t, 3, 2);
        ut_solver_config c = ut_solver_config_default();
        c.ramp_width_los_deg = 1e-6;
        c.ramp_width_reflection_deg = 1e-6;
        c.lateral_sigma_m = 0.0;
        // The geometric model alone (the evidence would rightly soften certain states).
        c.prior_floor = 0.0;
        c.cn0_evidence = 0;
        c.residual_evidence = 0;
        c.integrity_monitoring = 0;  // the two modes' models alone
        for (ut_mixture_method method : {UT_MIXTURE_CLOSED_FORM, UT_MIXTURE_ENUMERATION}) {
            c.mixture = method;
            SolverPtr s = make_solver(c);
            ut_result r;
            ASSERT_EQ(ut_solve(s.get(), &e, &r), UT_OK);
            const ut_solution &p = r.solutions[UT_MODE_PROBABILISTIC];
            const ut_solution &k = r.solutions[UT_MODE_CORRECTED];
            EXPECT_LT((position(p) - position(k)).norm(), 1e-3)
                << "offset " << offset << " method " << method;
            EXPECT_LT(error_m(p, t.ecef), kTolCorrectedM);
            for (size_t i = 0; i < sky.size(); ++i) {
                const double p_state[3] = {r.sats[i].prob_los, r.sats[i].prob_one_reflection,
                                           r.sats[i].prob_two_reflections};
                EXPECT_DOUBLE_EQ(p_state[t.state[i]], 1.0) << "satellite " << i;
            }
            // Sharp states: the covariance still carries the extra paths' sensitivity to the
            // lateral position (the standard solution's), so it is at least the corrected one.
            EXPECT_GE(p.utpl_3d_m, k.utpl_3d_m - 1e-9);
            EXPECT_LT(p.utpl_3d_m, 1.5 * k.utpl_3d_m);
            if (method == UT_MIXTURE_ENUMERATION) {
                EXPECT_EQ(r.hypotheses_evaluated, 1u);
            }
        }
    }
}

TEST(Synthetic, UncertainStatesWidenTheProtectionLevel) {
    Scene sc;
    const std::vector<SynthSat> sky = ut_test::robust_sky(sc, 7, 3, 2, 1, false);
    ut_epoch e;
    ut_test::make_epoch(sc, sky, &e);
    // The geometric ramps alone: the evidence (an informative C/N0, the residuals) and the
    // residual scaling of the UTPL would settle the states and the PL either way.
    ut_solver_config sharp = ut_solver_config_default();
    sharp.cn0_evidence = sharp.residual_evidence = sharp.utpl_variance_factor = 0;
    sharp.prior_floor = 0.0;
    sharp.ramp_width_los_deg = sharp.ramp_width_reflection_deg = 1e-6;
    ut_solver_config wide = sharp;
    wide.ramp_width_los_deg = wide.ramp_width_reflection_deg = 30.0;
    SolverPtr s1 = make_solver(sharp), s2 = make_solver(wide);
    ut_result r1, r2;
    ASSERT_EQ(ut_solve(s1.get(), &e, &r1), UT_OK);
    ASSERT_EQ(ut_solve(s2.get(), &e, &r2), UT_OK);
    EXPECT_GT(r2.solutions[UT_MODE_PROBABILISTIC].utpl_3d_m, r1.solutions[UT_MODE_PROBABILISTIC].utpl_3d_m);
    // The standard PL knows nothing of the trench.
    EXPECT_NEAR(r1.solutions[UT_MODE_STANDARD].hpl_m, r2.solutions[UT_MODE_STANDARD].hpl_m, 1e-9);
}

TEST(Synthetic, EnumerationAgreesWithClosedFormOnSmoothProbabilities) {
    // The enumeration solves each hypothesis with its image rows, the closed form with the
    // probability-weighted mean row: they differ in the cross-street direction of the
    // uncertain satellites only, so they agree to a small fraction of the protection level,
    // not to the micrometre (that equality, under shared rows, is Mixture.* above).
    Scene sc;
    sc.lateral_offset_m = 1.0;
    const std::vector<SynthSat> sky = ut_test::robust_sky(sc, 5, 3, 2, 0, false);
    ut_epoch e;
    ut_test::make_epoch(sc, sky, &e);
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
    EXPECT_EQ(b.probability_mass_dropped, 0.0);
    const ut_solution &pa = a.solutions[UT_MODE_PROBABILISTIC], &pb = b.solutions[UT_MODE_PROBABILISTIC];
    std::printf("closed vs enumeration: %.3f m apart, UTPL-3D %.3f / %.3f m, %llu hypotheses\n",
                (position(pa) - position(pb)).norm(), pa.utpl_3d_m, pb.utpl_3d_m,
                static_cast<unsigned long long>(b.hypotheses_evaluated));
    EXPECT_LT((position(pa) - position(pb)).norm(), 0.02 * pa.utpl_3d_m);
    EXPECT_NEAR(pa.utpl_3d_m, pb.utpl_3d_m, 0.1 * pa.utpl_3d_m);
}

TEST(Synthetic, AndroidViewMirrorsThePerSatelliteResults) {
    Scene sc;
    const std::vector<SynthSat> sky = ut_test::robust_sky(sc, 7, 3, 2, 1, false);
    ut_epoch e;
    const ut_test::SynthTruth t = ut_test::make_epoch(sc, sky, &e);
    SolverPtr s = make_solver(ut_solver_config_default());
    ut_result r;
    ASSERT_EQ(ut_solve(s.get(), &e, &r), UT_OK);
    static ut_gnss_measurement_corrections mc;
    ASSERT_EQ(ut_result_to_measurement_corrections(&r, UT_MODE_PROBABILISTIC, &mc), UT_OK);
    EXPECT_EQ(mc.num_satellites, sky.size());
    EXPECT_EQ(mc.toa_gps_nanoseconds_of_week, 345600000000000ull);
    EXPECT_TRUE(mc.has_environment_bearing);
    EXPECT_DOUBLE_EQ(mc.environment_bearing_degrees, sc.street_azimuth_deg);
    EXPECT_DOUBLE_EQ(mc.latitude_degrees, r.solutions[UT_MODE_PROBABILISTIC].lat_deg);
    EXPECT_NEAR(mc.latitude_degrees, sc.lat_deg, 1e-4);
    for (size_t i = 0; i < sky.size(); ++i) {
        EXPECT_DOUBLE_EQ(mc.sats[i].prob_sat_is_los, r.sats[i].prob_los);
        EXPECT_DOUBLE_EQ(mc.sats[i].excess_path_length_meters, r.sats[i].expected_extra_path_m);
        const bool reflected = t.state[i] == 1 || t.state[i] == 2;
        EXPECT_EQ((mc.sats[i].single_sat_correction_flags & UT_GNSS_HAS_REFLECTING_PLANE) != 0, reflected);
        if (reflected) {
            // The last bounce is on a facade: w_left to the left of the axis (or w_right to the
            // right), the facade facing into the street.
            const ut_facade &f = r.sats[i].reflecting_facade;
            const Eigen::Vector3d p = ut_test::llh_to_ecef(f.lat_deg, f.lon_deg, f.height_m);
            const Eigen::Vector3d ref = ut_test::llh_to_ecef(e.street_override.matched_lat_deg,
                                                             e.street_override.matched_lon_deg, 0.0);
            const Eigen::Matrix3d enu = ut_test::enu_basis(sc.lat_deg, sc.lon_deg);
            const double left_m = ut_test::street_left_normal_enu(sc.street_azimuth_deg).dot(enu * (p - ref));
            const bool on_left =
                std::fabs(std::remainder(f.azimuth_deg - (sc.street_azimuth_deg + 90.0), 360.0)) < 1e-6;
            EXPECT_NEAR(left_m, on_left ? sc.walls.w_left_m : -sc.walls.w_right_m, 0.05);
            EXPECT_GT(f.height_m, sc.height_m);  // the bounce is above the antenna
        }
    }
}

}  // namespace

namespace {

// Lateral offset (positive to the left) of a solution from the street axis of the scene.
double lateral_offset_of(const Scene &sc, const ut_epoch &e, const ut_solution &sol) {
    const Eigen::Matrix3d enu = ut_test::enu_basis(sc.lat_deg, sc.lon_deg);
    const Eigen::Vector3d axis = ut_test::llh_to_ecef(e.street_override.matched_lat_deg,
                                                      e.street_override.matched_lon_deg, sc.height_m);
    const Eigen::Vector3d n = enu.transpose() * ut_test::street_left_normal_enu(sc.street_azimuth_deg);
    return n.dot(position(sol) - axis);
}

TEST(Synthetic, CorrectedConvergesWhereTheEstimateLeavesTheTrench) {
    // A noisy sky whose least-squares answer lies beyond a facade. There the image model
    // measures the extra paths from the nearest point inside the street, and its rows must
    // agree with that, or Gauss-Newton chases a lateral gradient the model does not have and
    // never settles (UT_ERR_NOT_CONVERGED after max_iterations).
    Scene sc;
    sc.lateral_offset_m = 1.0;
    const double amp = 2.0;
    const int nsat = 16;
    std::vector<SynthSat> sky;
    for (int i = 0; i < nsat; ++i)
        sky.push_back({i % 2 ? UT_CONSTELLATION_GALILEO : UT_CONSTELLATION_GPS, i / 2 + 1,
                       std::fmod(137.5 * i, 360.0), 10.0 + 75.0 * std::fmod(0.618034 * (i + 1), 1.0)});
    ut_epoch e;
    ut_test::make_epoch(sc, sky, &e);
    for (int i = 0; i < nsat; ++i) e.sats[i].pseudorange_m += amp * std::sin(1.7 * i);
    for (ut_state_decision d : {UT_DECISION_GEOMETRY, UT_DECISION_EVIDENCE}) {
        ut_solver_config c = ut_solver_config_default();
        c.antenna_height_m = sc.antenna_height_m;
        c.state_decision = d;
        c.integrity_monitoring = 0;  // the premise needs the standard solution with every satellite
        SolverPtr s = make_solver(c);
        ut_result r;
        ut_solve(s.get(), &e, &r);
        // The premise: the corrected mode starts from the standard solution, beyond a facade.
        ASSERT_EQ(r.solutions[UT_MODE_STANDARD].status, UT_OK);
        const double start_m = lateral_offset_of(sc, e, r.solutions[UT_MODE_STANDARD]);
        ASSERT_TRUE(start_m > sc.walls.w_left_m || start_m < -sc.walls.w_right_m)
            << "start " << start_m << " m";
        const ut_solution &corr = r.solutions[UT_MODE_CORRECTED];
        std::printf("decision %d: corrected status %d, %d iterations, %.2f m from the axis\n", d, corr.status,
                    corr.iterations, corr.status == UT_OK ? lateral_offset_of(sc, e, corr) : NAN);
        ASSERT_EQ(corr.status, UT_OK);
        EXPECT_LE(corr.iterations, c.reclassify_iterations + 3);
    }
}

TEST(Synthetic, AModeAnswersTheSameWhateverElseIsAsked) {
    // Every trench mode starts from the same point whatever else is asked (LOS-only and the
    // probabilistic mode from the corrected solution, solved for them when not asked for):
    // their answers move by less than a millimetre (the standard solve that is only a start is
    // cut short).
    Scene sc;
    sc.lateral_offset_m = 1.0;
    const std::vector<SynthSat> sky = ut_test::robust_sky(sc, 7, 3, 2, 1, true);
    ut_epoch e;
    ut_test::make_epoch(sc, sky, &e);
    for (int i = 0; i < static_cast<int>(e.num_satellites); ++i)
        e.sats[i].pseudorange_m += 1.5 * std::sin(1.7 * i);  // noise, so that the modes differ
    ut_solver_config all = ut_solver_config_default();
    SolverPtr s_all = make_solver(all);
    ut_result r_all;
    ASSERT_EQ(ut_solve(s_all.get(), &e, &r_all), UT_OK);
    for (ut_mode m : {UT_MODE_LOS_ONLY, UT_MODE_CORRECTED, UT_MODE_PROBABILISTIC}) {
        ut_solver_config one = all;
        one.modes = UT_MODE_BIT(m);
        SolverPtr s_one = make_solver(one);
        ut_result r_one;
        ASSERT_EQ(ut_solve(s_one.get(), &e, &r_one), UT_OK) << "mode " << m;
        EXPECT_LT((position(r_one.solutions[m]) - position(r_all.solutions[m])).norm(), 1e-3) << "mode " << m;
        EXPECT_NEAR(r_one.solutions[m].utpl_h_m, r_all.solutions[m].utpl_h_m, 1e-3) << "mode " << m;
    }
}

TEST(Synthetic, RoadConstraintIsALateralMeasurementOfTheTrenchModes) {
    // ut.h "Road constraint": with road_sigma_m each trench mode's position moves by
    // -P n o / (n^T P n + sigma^2), o its lateral offset from the arc's axis and P its
    // position covariance, computed here from the unconstrained solution; the standard mode
    // and every covariance and level stay as they were; the gate leaves a solution alone.
    Scene sc;
    sc.lateral_offset_m = 2.5;  // the antenna 2.5 m left of the axis
    const std::vector<SynthSat> sky = ut_test::robust_sky(sc, 7, 3, 2, 1, true);
    ut_epoch e;
    const ut_test::SynthTruth truth = ut_test::make_epoch(sc, sky, &e);
    for (int i = 0; i < static_cast<int>(e.num_satellites); ++i)
        e.sats[i].pseudorange_m += 2.0 * std::sin(1.3 * i + 0.4);
    const Eigen::Matrix3d enu = ut_test::enu_basis(sc.lat_deg, sc.lon_deg);
    const Eigen::Vector3d n = enu.transpose() * ut_test::street_left_normal_enu(sc.street_azimuth_deg);
    const Eigen::Vector3d axis_point = truth.ecef - sc.lateral_offset_m * n;

    ut_solver_config off = ut_solver_config_default();
    ut_solver_config on = off, gated = off;
    on.road_sigma_m = gated.road_sigma_m = 3.0;
    on.road_gate_chi2 = 1e6;
    static ut_result r_off, r_on, r_gated;
    ASSERT_EQ(ut_solve(make_solver(off).get(), &e, &r_off), UT_OK);
    ASSERT_EQ(ut_solve(make_solver(on).get(), &e, &r_on), UT_OK);
    int moved = 0;
    for (ut_mode m : {UT_MODE_STANDARD, UT_MODE_LOS_ONLY, UT_MODE_CORRECTED, UT_MODE_PROBABILISTIC}) {
        const ut_solution &a = r_off.solutions[m], &b = r_on.solutions[m];
        Eigen::Matrix3d p;
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) p(i, j) = a.cov_ecef_m2[i][j];
        const double offset = n.dot(position(a) - axis_point);
        const Eigen::Vector3d expected =
            m == UT_MODE_STANDARD ? position(a)
                                  : Eigen::Vector3d(position(a) - p * n * (offset / (n.dot(p * n) + 9.0)));
        // 0.1 mm: the test's normal is the street's at the truth, the solver's at the matched point.
        EXPECT_LT((position(b) - expected).norm(), 1e-4) << "mode " << m;
        if (m != UT_MODE_STANDARD) {
            EXPECT_LT(std::fabs(n.dot(position(b) - axis_point)), std::fabs(offset)) << "mode " << m;
            moved += (position(b) - position(a)).norm() > 0.1;
        }
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) EXPECT_EQ(b.cov_ecef_m2[i][j], a.cov_ecef_m2[i][j]) << "mode " << m;
        EXPECT_EQ(b.utpl_h_m, a.utpl_h_m) << "mode " << m;
        EXPECT_EQ(b.hpl_m, a.hpl_m) << "mode " << m;
        // A gate below this solution's own offset leaves it as solved.
        gated.road_gate_chi2 = 0.5 * offset * offset / (n.dot(p * n) + 9.0);
        ASSERT_EQ(ut_solve(make_solver(gated).get(), &e, &r_gated), UT_OK);
        EXPECT_EQ((position(r_gated.solutions[m]) - position(a)).norm(), 0.0) << "mode " << m;
    }
    EXPECT_EQ(moved, 3);

    ut_solver *bad = nullptr;
    ut_solver_config neg = off;
    neg.road_sigma_m = -1.0;
    EXPECT_EQ(ut_solver_create(&neg, nullptr, &bad), UT_ERR_INVALID_CONFIG);
    ut_solver_config no_gate = on;
    no_gate.road_gate_chi2 = 0.0;
    EXPECT_EQ(ut_solver_create(&no_gate, nullptr, &bad), UT_ERR_INVALID_CONFIG);
    EXPECT_EQ(bad, nullptr);
}

}  // namespace
