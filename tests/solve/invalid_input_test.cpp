// One test per status ut_solve / ut_solver_create / the Android view can return for bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>

#include "map/gpkg_test_writer.hpp"
#include "map/map_test_util.hpp"
#include "solve/synthetic.hpp"
#include "urbantrench/ut.h"

namespace {

class InvalidInput : public ::testing::Test {
  protected:
    void SetUp() override {
        sky_ = ut_test::robust_sky(sc_, 7, 2, 1, 0, false);
        ut_test::make_epoch(sc_, sky_, &e_);
        ut_solver_destroy(s_);  // some tests call SetUp() again for a fresh epoch
        s_ = nullptr;
        ASSERT_EQ(ut_solver_create(nullptr, nullptr, &s_), UT_OK);
        ASSERT_EQ(ut_solve(s_, &e_, &r_), UT_OK) << "the unmodified epoch must solve";
    }
    void TearDown() override { ut_solver_destroy(s_); }
    ut_status solve() { return ut_solve(s_, &e_, &r_); }
    void expect_all_modes(ut_status st) {
        for (int m = 0; m < UT_NUM_MODES; ++m) EXPECT_EQ(r_.solutions[m].status, st) << "mode " << m;
        EXPECT_TRUE(std::isnan(r_.solutions[UT_MODE_STANDARD].ecef_m[0]));
    }
    ut_test::Scene sc_;
    std::vector<ut_test::SynthSat> sky_;
    ut_epoch e_;
    ut_result r_;
    ut_solver *s_ = nullptr;
};

TEST_F(InvalidInput, NullArguments) {
    EXPECT_EQ(ut_solve(nullptr, &e_, &r_), UT_ERR_NULL_ARGUMENT);
    EXPECT_EQ(ut_solve(s_, nullptr, &r_), UT_ERR_NULL_ARGUMENT);
    EXPECT_EQ(ut_solve(s_, &e_, nullptr), UT_ERR_NULL_ARGUMENT);
    EXPECT_EQ(ut_solver_create(nullptr, nullptr, nullptr), UT_ERR_NULL_ARGUMENT);
    static ut_gnss_measurement_corrections mc;
    EXPECT_EQ(ut_result_to_measurement_corrections(nullptr, UT_MODE_STANDARD, &mc), UT_ERR_NULL_ARGUMENT);
    ut_solver_destroy(nullptr);  // accepted
}

TEST_F(InvalidInput, TooManySatellites) {
    e_.num_satellites = UT_MAX_SATELLITES + 1;
    EXPECT_EQ(solve(), UT_ERR_TOO_MANY_SATELLITES);
    expect_all_modes(UT_ERR_TOO_MANY_SATELLITES);
}

TEST_F(InvalidInput, NaNPseudorange) {
    e_.sats[2].pseudorange_m = NAN;
    EXPECT_EQ(solve(), UT_ERR_NOT_FINITE);
    expect_all_modes(UT_ERR_NOT_FINITE);
}

TEST_F(InvalidInput, NaNInRoughFixAndOverride) {
    e_.rough_height_m = NAN;
    EXPECT_EQ(solve(), UT_ERR_NOT_FINITE);
    SetUp();
    e_.street_override.trench.w_left_m = NAN;
    EXPECT_EQ(solve(), UT_ERR_NOT_FINITE);
}

TEST_F(InvalidInput, LatitudeOutOfRange) {
    e_.rough_lat_deg = 91.0;
    EXPECT_EQ(solve(), UT_ERR_LATITUDE_OUT_OF_RANGE);
}

TEST_F(InvalidInput, PositionNotNearEarth) {
    e_.rough_height_m = 2e5;
    EXPECT_EQ(solve(), UT_ERR_POSITION_NOT_NEAR_EARTH);
    expect_all_modes(UT_ERR_POSITION_NOT_NEAR_EARTH);
}

TEST_F(InvalidInput, TimeOutOfRange) {
    e_.tow_s = 604800.0;
    EXPECT_EQ(solve(), UT_ERR_TIME_OUT_OF_RANGE);
}

TEST_F(InvalidInput, UnknownConstellation) {
    e_.sats[1].constellation = static_cast<ut_constellation>(7);
    EXPECT_EQ(solve(), UT_ERR_UNKNOWN_CONSTELLATION);
}

TEST_F(InvalidInput, SigmaNotPositive) {
    e_.sats[0].sigma_m = -1.0;
    EXPECT_EQ(solve(), UT_ERR_SIGMA_NOT_POSITIVE);
}

TEST_F(InvalidInput, SatelliteNotInOrbit) {
    e_.sats[3].sat_ecef_m[0] = e_.sats[3].sat_ecef_m[1] = e_.sats[3].sat_ecef_m[2] = 1e6;
    EXPECT_EQ(solve(), UT_ERR_SATELLITE_NOT_IN_ORBIT);
}

TEST_F(InvalidInput, DuplicateSatellite) {
    e_.sats[4].prn = e_.sats[1].prn;
    e_.sats[4].constellation = e_.sats[1].constellation;
    EXPECT_EQ(solve(), UT_ERR_DUPLICATE_SATELLITE);
    // The same PRN in another constellation is a different satellite.
    SetUp();
    e_.sats[4].prn = e_.sats[1].prn;
    e_.sats[4].constellation = UT_CONSTELLATION_GALILEO;
    EXPECT_EQ(solve(), UT_OK);
}

TEST_F(InvalidInput, OverrideWidthAndHeight) {
    e_.street_override.trench.w_right_m = 0.0;
    EXPECT_EQ(solve(), UT_ERR_WIDTH_NOT_POSITIVE);
    SetUp();
    e_.street_override.trench.h_left_m = -1.0;
    EXPECT_EQ(solve(), UT_ERR_HEIGHT_NEGATIVE);
}

TEST_F(InvalidInput, TooFewSatellites) {
    e_.num_satellites = 3;
    EXPECT_EQ(solve(), UT_ERR_TOO_FEW_SATELLITES);
    expect_all_modes(UT_ERR_TOO_FEW_SATELLITES);
}

TEST_F(InvalidInput, TooFewForOneModeOnly) {
    // Three LOS satellites and a few reflected ones: enough for the standard solution, not
    // for the LOS-only one.
    // Unmonitored, so that the standard solution keeps the reflected satellites.
    std::vector<ut_test::SynthSat> sky = ut_test::robust_sky(sc_, 3, 4, 0, 0, false);
    ut_test::make_epoch(sc_, sky, &e_);
    ut_solver_config c = ut_solver_config_default();
    c.integrity_monitoring = 0;
    c.state_decision = UT_DECISION_GEOMETRY;  // exactly the three the geometry calls LOS
    ut_solver_destroy(s_);
    ASSERT_EQ(ut_solver_create(&c, nullptr, &s_), UT_OK);
    EXPECT_EQ(solve(), UT_ERR_TOO_FEW_SATELLITES);
    EXPECT_EQ(r_.solutions[UT_MODE_STANDARD].status, UT_OK);
    EXPECT_EQ(r_.solutions[UT_MODE_LOS_ONLY].status, UT_ERR_TOO_FEW_SATELLITES);

}

TEST_F(InvalidInput, AllBelowHorizon) {
    // Seen from the antipode every satellite is below the horizon.
    e_.rough_lat_deg = -sc_.lat_deg;
    e_.rough_lon_deg = sc_.lon_deg + 180.0;
    EXPECT_EQ(solve(), UT_ERR_ALL_BELOW_HORIZON);
    expect_all_modes(UT_ERR_ALL_BELOW_HORIZON);
}

TEST_F(InvalidInput, NoMapNoOverride) {
    e_.use_street_override = 0;
    EXPECT_EQ(solve(), UT_ERR_NO_MAP);
    EXPECT_EQ(r_.solutions[UT_MODE_STANDARD].status, UT_OK);
    for (ut_mode m : {UT_MODE_LOS_ONLY, UT_MODE_CORRECTED, UT_MODE_PROBABILISTIC})
        EXPECT_EQ(r_.solutions[m].status, UT_ERR_NO_MAP);
    static ut_gnss_measurement_corrections mc;
    EXPECT_EQ(ut_result_to_measurement_corrections(&r_, UT_MODE_CORRECTED, &mc), UT_ERR_NO_MAP);
}

TEST_F(InvalidInput, MapMismatch) {
    // A one-arc map 2 km away from the fix.
    ut_test::TempDir dir;
    const std::string path = dir.file("far.gpkg");
    ut_test::TestArc arc;
    arc.arc_id = 1;
    const double lat = sc_.lat_deg + 0.02, lon = sc_.lon_deg;
    arc.points = {{lon, lat}, {lon + 0.001, lat + 0.001}};
    ASSERT_EQ(ut_test::write_test_map(path, {arc}), "");
    ut_map *map = nullptr;
    ASSERT_EQ(ut_map_open(path.c_str(), &map), UT_OK);
    ut_solver *with_map = nullptr;
    ASSERT_EQ(ut_solver_create(nullptr, map, &with_map), UT_OK);
    e_.use_street_override = 0;
    EXPECT_EQ(ut_solve(with_map, &e_, &r_), UT_ERR_MAP_MISMATCH);
    EXPECT_EQ(r_.solutions[UT_MODE_STANDARD].status, UT_OK);
    EXPECT_EQ(r_.solutions[UT_MODE_PROBABILISTIC].status, UT_ERR_MAP_MISMATCH);
    // The override wins over the map.
    e_.use_street_override = 1;
    EXPECT_EQ(ut_solve(with_map, &e_, &r_), UT_OK);
    EXPECT_TRUE(r_.street_from_override);
    ut_solver_destroy(with_map);
    ut_map_close(map);
}

TEST_F(InvalidInput, InvalidConfig) {
    ut_solver *t = nullptr;
    ut_solver_config c = ut_solver_config_default();
    c.sigma0_m = -1.0;
    EXPECT_EQ(ut_solver_create(&c, nullptr, &t), UT_ERR_INVALID_CONFIG);
    EXPECT_EQ(t, nullptr);
    c = ut_solver_config_default();
    c.modes = 0;
    EXPECT_EQ(ut_solver_create(&c, nullptr, &t), UT_ERR_INVALID_CONFIG);
    c = ut_solver_config_default();
    c.k_utpl = NAN;
    EXPECT_EQ(ut_solver_create(&c, nullptr, &t), UT_ERR_INVALID_CONFIG);
    c = ut_solver_config_default();
    volatile int bad_method = 5;
    c.mixture = static_cast<ut_mixture_method>(bad_method);
    EXPECT_EQ(ut_solver_create(&c, nullptr, &t), UT_ERR_INVALID_CONFIG);
}

TEST_F(InvalidInput, SingularGeometry) {
    // Every satellite in the same direction.
    for (size_t i = 1; i < e_.num_satellites; ++i)
        for (int k = 0; k < 3; ++k)
            e_.sats[i].sat_ecef_m[k] = e_.sats[0].sat_ecef_m[k] * (1.0 + 1e-3 * static_cast<double>(i));
    EXPECT_EQ(solve(), UT_ERR_SINGULAR_GEOMETRY);
}

TEST_F(InvalidInput, NotConverged) {
    ut_solver *t = nullptr;
    ut_solver_config c = ut_solver_config_default();
    c.max_iterations = 1;
    ASSERT_EQ(ut_solver_create(&c, nullptr, &t), UT_OK);
    EXPECT_EQ(ut_solve(t, &e_, &r_), UT_ERR_NOT_CONVERGED);
    EXPECT_EQ(r_.solutions[UT_MODE_STANDARD].status, UT_ERR_NOT_CONVERGED);
    ut_solver_destroy(t);
}

TEST_F(InvalidInput, InvalidModeInAndroidView) {
    static ut_gnss_measurement_corrections mc;
    volatile int bad_mode = 9;
    EXPECT_EQ(ut_result_to_measurement_corrections(&r_, static_cast<ut_mode>(bad_mode), &mc),
              UT_ERR_INVALID_MODE);
    EXPECT_EQ(ut_result_to_measurement_corrections(&r_, UT_MODE_PROBABILISTIC, &mc), UT_OK);
}

}  // namespace
