// Standard HPL/VPL and single-hypothesis UTPL through ut_solve on a geometry small enough
// to invert by hand: four satellites at 30 deg elevation, azimuths 0/90/180/270, plus one
// at the zenith, all sigma 1 m, GPS only, noise-free, no buildings.
//
// G rows (ENU, clock) = [-cos30 sin az, -cos30 cos az, -sin30, 1] and [0, 0, -1, 1]:
//   G^T G = diag(1.5, 1.5) (+) [[2, -3], [-3, 5]] in (E, N) and (U, clock)
//   C_EE = C_NN = 1/1.5 = 0.666667 m^2, C_EN = 0, C_UU = 5 / (2*5 - 9) = 5 m^2
//   HPL = 6.18 * sqrt(0.666667) = 6.18 * 0.816497 = 5.045949 m, VPL = 5.33 * sqrt(5) = 11.918242 m
//   UTPL_3D = 6.18 * sqrt(5) = 6.18 * 2.236068 = 13.818900 m, UTPL_H = 5.045949 m, UTPL_V = 13.818900 m
#include <gtest/gtest.h>

#include "integrity/protection.hpp"
#include "solve/synthetic.hpp"
#include "urbantrench/ut.h"

namespace {

constexpr double kTolM = 1e-5;

TEST(Protection, HandComputedGeometry) {
    ut_test::Scene sc;
    sc.walls = {8.0, 10.0, 0.0, 0.0};
    const std::vector<ut_test::SynthSat> sky = {{UT_CONSTELLATION_GPS, 1, 0.0, 30.0},
                                                {UT_CONSTELLATION_GPS, 2, 90.0, 30.0},
                                                {UT_CONSTELLATION_GPS, 3, 180.0, 30.0},
                                                {UT_CONSTELLATION_GPS, 4, 270.0, 30.0},
                                                {UT_CONSTELLATION_GPS, 5, 0.0, 90.0}};
    static ut_epoch e;
    ut_test::make_epoch(sc, sky, &e);
    for (size_t i = 0; i < e.num_satellites; ++i) e.sats[i].sigma_m = 1.0;
    ut_solver_config c = ut_solver_config_default();
    c.modes = UT_MODE_BIT(UT_MODE_STANDARD);
    // The textbook levels: without the monitor, hpl/vpl are the classic ones and the UTPL
    // is the covariance's alone (tests/integrity checks the solution-separation levels).
    c.integrity_monitoring = 0;
    ut_solver *s = nullptr;
    ASSERT_EQ(ut_solver_create(&c, nullptr, &s), UT_OK);
    static ut_result r;
    ASSERT_EQ(ut_solve(s, &e, &r), UT_OK);
    const ut_solution &sol = r.solutions[UT_MODE_STANDARD];
    EXPECT_NEAR(sol.cov_enu_m2[0][0], 2.0 / 3.0, 1e-9);
    EXPECT_NEAR(sol.cov_enu_m2[1][1], 2.0 / 3.0, 1e-9);
    EXPECT_NEAR(sol.cov_enu_m2[2][2], 5.0, 1e-8);
    EXPECT_NEAR(sol.cov_enu_m2[0][1], 0.0, 1e-6);
    EXPECT_NEAR(sol.hpl_m, 5.045949, kTolM);
    EXPECT_NEAR(sol.vpl_m, 11.918242, kTolM);
    EXPECT_NEAR(sol.utpl_3d_m, 13.818900, kTolM);
    EXPECT_NEAR(sol.utpl_h_m, 5.045949, kTolM);
    EXPECT_NEAR(sol.utpl_v_m, 13.818900, kTolM);
    EXPECT_NEAR(sol.hpl_classic_m, 5.045949, kTolM);
    EXPECT_NEAR(sol.vpl_classic_m, 11.918242, kTolM);
    // Monitored, the classic levels are unchanged and kept beside the new ones.
    c.integrity_monitoring = 1;
    ut_solver *m = nullptr;
    ASSERT_EQ(ut_solver_create(&c, nullptr, &m), UT_OK);
    ASSERT_EQ(ut_solve(m, &e, &r), UT_OK);
    EXPECT_NEAR(r.solutions[UT_MODE_STANDARD].hpl_classic_m, 5.045949, kTolM);
    EXPECT_NEAR(r.solutions[UT_MODE_STANDARD].vpl_classic_m, 11.918242, kTolM);
    EXPECT_EQ(r.solutions[UT_MODE_STANDARD].integrity.dof, 1);
    EXPECT_EQ(r.solutions[UT_MODE_STANDARD].integrity.test_run, 1);
    ut_solver_destroy(m);
    // Modes not requested say so.
    EXPECT_EQ(r.solutions[UT_MODE_PROBABILISTIC].status, UT_ERR_INVALID_MODE);
    ut_solver_destroy(s);
}

TEST(Protection, CorrelatedHorizontalCovariance) {
    // The MAAST form on a covariance with an EN correlation, by hand:
    // C_EE = 4, C_NN = 1, C_EN = 2: (4+1)/2 + sqrt(1.5^2 + 2^2) = 2.5 + 2.5 = 5,
    // HPL = 6.18 * sqrt(5) = 13.818900 m; C_UU = 9: VPL = 5.33 * 3 = 15.99 m.
    Eigen::Matrix3d c;
    c << 4, 2, 0.3, 2, 1, -0.2, 0.3, -0.2, 9;
    double hpl = 0, vpl = 0;
    ut::integrity::standard_protection(c, 6.18, 5.33, &hpl, &vpl);
    EXPECT_NEAR(hpl, 13.818900, kTolM);
    EXPECT_NEAR(vpl, 15.99, kTolM);
}

}  // namespace
