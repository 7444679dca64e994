// ut_map_match / ut_map_candidates on hand-placed streets with answers written out.
#include <cmath>
#include <cstring>

#include <gtest/gtest.h>

#include "map/map_test_util.hpp"
#include "urbantrench/ut.h"

namespace {

using ut_test::east_deg;
using ut_test::meridian_radius_m;
using ut_test::north_deg;
using ut_test::TestArc;

constexpr double kTolM = 1e-3;  // 1 mm
constexpr double kTolAzimuthDeg = 1e-8;
constexpr double kLat = 60.17, kLon = 24.94;

// Bearing change between meridians east_m apart at lat_deg.
double convergence_deg(double lat_deg, double east_m) {
    return east_deg(lat_deg, east_m) * std::sin(lat_deg * ut_test::kPi / 180.0);
}

class MapFixture : public ::testing::Test {
  protected:
    void open(const std::vector<TestArc> &arcs, const ut_test::MapOptions &o = {}) {
        const std::string path = dir_.file("map.gpkg");
        ASSERT_EQ(ut_test::write_test_map(path, arcs, o), "");
        ASSERT_EQ(ut_map_open(path.c_str(), &map_), UT_OK);
    }
    void TearDown() override { ut_map_close(map_); }
    ut_test::TempDir dir_;
    ut_map *map_ = nullptr;
};

// A street along the meridian 24.94 E from 60.17 N to 60.18 N.
TestArc north_south_street(bool northward) {
    TestArc a;
    a.arc_id = 7;
    a.source_id = 123456789;
    a.points = {{kLon, kLat}, {kLon, kLat + 0.01}};
    if (!northward) std::swap(a.points[0], a.points[1]);
    a.w_left_m = 6.5;
    a.w_right_m = 7.5;
    a.h_left_m = 21.0;
    a.h_right_m = 15.0;
    a.coverage_left = 0.75;
    a.coverage_right = 0.5;
    a.w_left_spread_m = 0.25;
    a.w_right_spread_m = 0.5;
    a.h_left_spread_m = 1.0;
    a.h_right_spread_m = 2.0;
    return a;
}

// Meridian arc length between two latitudes, from the radius of curvature at their mean
// (the third-order term is below a micrometre over a kilometre).
double meridian_arc_m(double lat0_deg, double lat1_deg) {
    return meridian_radius_m(0.5 * (lat0_deg + lat1_deg)) * (lat1_deg - lat0_deg) * ut_test::kPi / 180.0;
}

TEST_F(MapFixture, PointThreeMetresEastOfNorthwardStreet) {
    open({north_south_street(true)});
    const double q_lat = 60.175;
    const double q_lon = kLon + east_deg(q_lat, 3.0);
    ut_match m;
    ASSERT_EQ(ut_map_match(map_, q_lat, q_lon, NAN, 50.0, &m), UT_OK);
    EXPECT_EQ(m.arc_id, 7);
    EXPECT_EQ(m.source_id, 123456789);
    EXPECT_NEAR(m.lateral_offset_m, -3.0, kTolM);  // east of a northward street is its right
    EXPECT_NEAR(m.distance_m, 3.0, kTolM);
    // The azimuth is seen from the query point: a meridian 3 m to the west converges toward
    // it northward by the meridian convergence, delta_lon * sin(lat) = 4.69e-5 deg.
    EXPECT_NEAR(m.street_azimuth_deg, convergence_deg(q_lat, 3.0), kTolAzimuthDeg);
    EXPECT_GE(m.street_azimuth_deg, 0.0);
    EXPECT_LT(m.street_azimuth_deg, 360.0);
    // 0.005 deg of latitude at 60.1725 N: M = 6,383,5xx m, so about 557.1 m.
    EXPECT_NEAR(m.along_track_m, meridian_arc_m(kLat, q_lat), kTolM);
    EXPECT_NEAR(m.arc_length_m, meridian_arc_m(kLat, kLat + 0.01), kTolM);
    EXPECT_NEAR(m.matched_lat_deg, q_lat, north_deg(q_lat, kTolM));
    EXPECT_NEAR(m.matched_lon_deg, kLon, east_deg(q_lat, kTolM));
    EXPECT_TRUE(std::isnan(m.heading_difference_deg));
    EXPECT_NEAR(m.score, m.distance_m, 1e-12);
    EXPECT_EQ(m.trench.w_left_m, 6.5);
    EXPECT_EQ(m.trench.w_right_m, 7.5);
    EXPECT_EQ(m.trench.h_left_m, 21.0);
    EXPECT_EQ(m.trench.h_right_m, 15.0);
    EXPECT_EQ(m.coverage_left, 0.75);
    EXPECT_EQ(m.coverage_right, 0.5);
    EXPECT_EQ(m.w_left_spread_m, 0.25);
    EXPECT_EQ(m.w_right_spread_m, 0.5);
    EXPECT_EQ(m.h_left_spread_m, 1.0);
    EXPECT_EQ(m.h_right_spread_m, 2.0);
}

TEST_F(MapFixture, PointThreeMetresEastOfSouthwardStreet) {
    open({north_south_street(false)});
    const double q_lat = 60.175;
    ut_match m;
    ASSERT_EQ(ut_map_match(map_, q_lat, kLon + east_deg(q_lat, 3.0), NAN, 50.0, &m), UT_OK);
    EXPECT_NEAR(m.lateral_offset_m, 3.0, kTolM);  // east of a southward street is its left
    EXPECT_NEAR(m.street_azimuth_deg, 180.0 + convergence_deg(q_lat, 3.0), kTolAzimuthDeg);
    EXPECT_NEAR(m.along_track_m, meridian_arc_m(q_lat, kLat + 0.01), kTolM);
}

TEST_F(MapFixture, WestSideIsLeftOfNorthwardStreet) {
    open({north_south_street(true)});
    ut_match m;
    ASSERT_EQ(ut_map_match(map_, 60.172, kLon - east_deg(60.172, 4.25), NAN, 50.0, &m), UT_OK);
    EXPECT_NEAR(m.lateral_offset_m, 4.25, kTolM);
    EXPECT_NEAR(m.along_track_m, meridian_arc_m(kLat, 60.172), kTolM);
}

TEST_F(MapFixture, BeyondTheEndMatchesTheEndVertex) {
    open({north_south_street(true)});
    // 30 m south and 40 m east of the first vertex: 50 m from it.
    const double q_lat = kLat - north_deg(kLat, 30.0);
    ut_match m;
    ASSERT_EQ(ut_map_match(map_, q_lat, kLon + east_deg(q_lat, 40.0), NAN, 60.0, &m), UT_OK);
    EXPECT_NEAR(m.distance_m, 50.0, 2 * kTolM);
    EXPECT_NEAR(m.along_track_m, 0.0, kTolM);
    EXPECT_NEAR(m.matched_lat_deg, kLat, 1e-9);
    EXPECT_LT(m.lateral_offset_m, 0.0);
    EXPECT_EQ(ut_map_match(map_, q_lat, kLon + east_deg(q_lat, 40.0), NAN, 49.9, &m), UT_ERR_MAP_NO_ARC_NEAR);
}

TEST_F(MapFixture, CollinearVerticesAddUpAlongTrack) {
    TestArc a = north_south_street(true);
    a.points = {{kLon, kLat}, {kLon, kLat + 0.002}, {kLon, kLat + 0.004}, {kLon, kLat + 0.01}};
    open({a});
    const double q_lat = 60.177;
    ut_match m;
    ASSERT_EQ(ut_map_match(map_, q_lat, kLon + east_deg(q_lat, 2.0), NAN, 50.0, &m), UT_OK);
    EXPECT_NEAR(m.along_track_m, meridian_arc_m(kLat, q_lat), kTolM);
    EXPECT_NEAR(m.arc_length_m, meridian_arc_m(kLat, kLat + 0.01), kTolM);
    EXPECT_NEAR(m.lateral_offset_m, -2.0, kTolM);
}

TEST_F(MapFixture, EastwardStreetHasAzimuth90AndNorthIsLeft) {
    TestArc a;
    a.arc_id = 1;
    a.points = {{kLon - 0.0005, kLat}, {kLon + 0.0005, kLat}};  // 55 m: the chord sags < 0.03 mm
    open({a});
    ut_match m;
    ASSERT_EQ(ut_map_match(map_, kLat + north_deg(kLat, 5.0), kLon + 0.0001, NAN, 50.0, &m), UT_OK);
    EXPECT_NEAR(m.street_azimuth_deg, 90.0, 1e-3);  // 0.0005 deg of convergence from the midpoint
    EXPECT_NEAR(m.lateral_offset_m, 5.0, kTolM);
    const double deg_per_m = east_deg(kLat, 1.0);
    EXPECT_NEAR(m.along_track_m, 0.0006 / deg_per_m, kTolM);
}

// Two streets crossing at (kLat, kLon): A north-south (44 m), B east-west (55 m).
// The query is 4 m east of A and 2 m north of B.
class Crossing : public MapFixture {
  protected:
    void SetUp() override {
        TestArc a, b;
        a.arc_id = 1;
        a.points = {{kLon, kLat - 0.0002}, {kLon, kLat + 0.0002}};
        b.arc_id = 2;
        b.points = {{kLon - 0.0005, kLat}, {kLon + 0.0005, kLat}};
        open({a, b});
        q_lat_ = kLat + north_deg(kLat, 2.0);
        q_lon_ = kLon + east_deg(q_lat_, 4.0);
    }
    double q_lat_ = 0, q_lon_ = 0;
};

TEST_F(Crossing, WithoutHeadingTheNearestWins) {
    ut_match m;
    ASSERT_EQ(ut_map_match(map_, q_lat_, q_lon_, NAN, 30.0, &m), UT_OK);
    EXPECT_EQ(m.arc_id, 2);
    EXPECT_NEAR(m.distance_m, 2.0, kTolM);
}

TEST_F(Crossing, HeadingAlongTheFartherStreetWins) {
    // A: 4 + 20 sin 0 = 4; B: 2 + 20 sin 90 = 22.
    for (double heading : {0.0, 180.0, 360.0, -180.0, 2.0}) {
        ut_match m;
        ASSERT_EQ(ut_map_match(map_, q_lat_, q_lon_, heading, 30.0, &m), UT_OK);
        EXPECT_EQ(m.arc_id, 1) << heading;
        EXPECT_NEAR(m.distance_m, 4.0, kTolM);
        const double expected_diff = heading == 2.0 ? 2.0 : 0.0;
        EXPECT_NEAR(m.heading_difference_deg, expected_diff, 1e-3);
        EXPECT_NEAR(m.score, 4.0 + 20.0 * std::sin(expected_diff * ut_test::kPi / 180.0), kTolM);
    }
}

TEST_F(Crossing, HeadingAlongTheNearerStreetKeepsIt) {
    for (double heading : {90.0, 270.0, 45.0, 135.0}) {
        ut_match m;
        ASSERT_EQ(ut_map_match(map_, q_lat_, q_lon_, heading, 30.0, &m), UT_OK);
        EXPECT_EQ(m.arc_id, 2) << heading;
    }
}

TEST_F(Crossing, SmallDistanceAdvantageLosesToAlignment) {
    // Heading 10 deg east of north: A scores 4 + 20 sin 10 = 7.47, B 2 + 20 sin 80 = 21.70.
    ut_match m;
    ASSERT_EQ(ut_map_match(map_, q_lat_, q_lon_, 10.0, 30.0, &m), UT_OK);
    EXPECT_EQ(m.arc_id, 1);
    EXPECT_NEAR(m.score, 4.0 + 20.0 * std::sin(10.0 * ut_test::kPi / 180.0), kTolM);
    EXPECT_NEAR(m.heading_difference_deg, 10.0, 1e-3);
}

TEST_F(Crossing, CandidatesAreSortedByScore) {
    ut_match c[4];
    size_t n = 99;
    ASSERT_EQ(ut_map_candidates(map_, q_lat_, q_lon_, 0.0, 30.0, c, 4, &n), UT_OK);
    ASSERT_EQ(n, 2u);
    EXPECT_EQ(c[0].arc_id, 1);
    EXPECT_EQ(c[1].arc_id, 2);
    EXPECT_NEAR(c[0].score, 4.0, kTolM);
    EXPECT_NEAR(c[1].score, 22.0, kTolM);
    EXPECT_NEAR(c[1].heading_difference_deg, 90.0, 1e-3);

    ASSERT_EQ(ut_map_candidates(map_, q_lat_, q_lon_, NAN, 30.0, c, 4, &n), UT_OK);
    ASSERT_EQ(n, 2u);
    EXPECT_EQ(c[0].arc_id, 2);
    EXPECT_EQ(c[1].arc_id, 1);

    ASSERT_EQ(ut_map_candidates(map_, q_lat_, q_lon_, 0.0, 30.0, c, 1, &n), UT_OK);
    ASSERT_EQ(n, 1u);
    EXPECT_EQ(c[0].arc_id, 1);

    // Only B within 3 m.
    ASSERT_EQ(ut_map_candidates(map_, q_lat_, q_lon_, 0.0, 3.0, c, 4, &n), UT_OK);
    ASSERT_EQ(n, 1u);
    EXPECT_EQ(c[0].arc_id, 2);
}

TEST_F(Crossing, CandidatesWithZeroCapacity) {
    size_t n = 99;
    EXPECT_EQ(ut_map_candidates(map_, q_lat_, q_lon_, NAN, 30.0, nullptr, 0, &n), UT_OK);
    EXPECT_EQ(n, 0u);
    n = 99;
    EXPECT_EQ(ut_map_candidates(map_, q_lat_ + 0.01, q_lon_, NAN, 30.0, nullptr, 0, &n),
              UT_ERR_MAP_NO_ARC_NEAR);
    EXPECT_EQ(n, 0u);
}

TEST_F(Crossing, NothingNear) {
    ut_match m;
    std::memset(&m, 0x5A, sizeof m);
    const ut_match before = m;
    EXPECT_EQ(ut_map_match(map_, q_lat_ + 0.01, q_lon_, NAN, 30.0, &m), UT_ERR_MAP_NO_ARC_NEAR);
    EXPECT_EQ(std::memcmp(&m, &before, sizeof m), 0);  // untouched on failure
    // Far away on the globe, including the poles and the antimeridian.
    EXPECT_EQ(ut_map_match(map_, -33.9, 151.2, NAN, 1000.0, &m), UT_ERR_MAP_NO_ARC_NEAR);
    EXPECT_EQ(ut_map_match(map_, 90.0, 0.0, NAN, 1000.0, &m), UT_ERR_MAP_NO_ARC_NEAR);
    EXPECT_EQ(ut_map_match(map_, -90.0, 0.0, 45.0, 1000.0, &m), UT_ERR_MAP_NO_ARC_NEAR);
    EXPECT_EQ(ut_map_match(map_, 0.0, 180.0, NAN, 1000.0, &m), UT_ERR_MAP_NO_ARC_NEAR);
    size_t n = 99;
    ut_match c[2];
    EXPECT_EQ(ut_map_candidates(map_, q_lat_ + 0.01, q_lon_, NAN, 30.0, c, 2, &n), UT_ERR_MAP_NO_ARC_NEAR);
    EXPECT_EQ(n, 0u);
}

TEST_F(Crossing, HugeRadiusFindsBoth) {
    ut_match c[4];
    size_t n = 0;
    ASSERT_EQ(ut_map_candidates(map_, 0.0, 0.0, NAN, 2.0e7, c, 4, &n), UT_OK);
    EXPECT_EQ(n, 2u);
}

TEST_F(Crossing, LongitudeIsTakenModulo360) {
    ut_match a, b;
    ASSERT_EQ(ut_map_match(map_, q_lat_, q_lon_, NAN, 30.0, &a), UT_OK);
    ASSERT_EQ(ut_map_match(map_, q_lat_, q_lon_ + 720.0, NAN, 30.0, &b), UT_OK);
    EXPECT_EQ(a.arc_id, b.arc_id);
    EXPECT_NEAR(a.distance_m, b.distance_m, 1e-6);
}

TEST_F(Crossing, InvalidArguments) {
    ut_match m;
    size_t n = 0;
    EXPECT_EQ(ut_map_match(nullptr, q_lat_, q_lon_, NAN, 30.0, &m), UT_ERR_NULL_ARGUMENT);
    EXPECT_EQ(ut_map_match(map_, q_lat_, q_lon_, NAN, 30.0, nullptr), UT_ERR_NULL_ARGUMENT);
    EXPECT_EQ(ut_map_match(map_, NAN, q_lon_, NAN, 30.0, &m), UT_ERR_NOT_FINITE);
    EXPECT_EQ(ut_map_match(map_, q_lat_, INFINITY, NAN, 30.0, &m), UT_ERR_NOT_FINITE);
    EXPECT_EQ(ut_map_match(map_, q_lat_, q_lon_, INFINITY, 30.0, &m), UT_ERR_NOT_FINITE);
    EXPECT_EQ(ut_map_match(map_, q_lat_, q_lon_, NAN, NAN, &m), UT_ERR_NOT_FINITE);
    EXPECT_EQ(ut_map_match(map_, q_lat_, q_lon_, NAN, INFINITY, &m), UT_ERR_NOT_FINITE);
    EXPECT_EQ(ut_map_match(map_, 90.5, q_lon_, NAN, 30.0, &m), UT_ERR_LATITUDE_OUT_OF_RANGE);
    EXPECT_EQ(ut_map_match(map_, -91.0, q_lon_, NAN, 30.0, &m), UT_ERR_LATITUDE_OUT_OF_RANGE);
    EXPECT_EQ(ut_map_match(map_, q_lat_, q_lon_, NAN, 0.0, &m), UT_ERR_DISTANCE_NOT_POSITIVE);
    EXPECT_EQ(ut_map_match(map_, q_lat_, q_lon_, NAN, -5.0, &m), UT_ERR_DISTANCE_NOT_POSITIVE);
    EXPECT_EQ(ut_map_candidates(nullptr, q_lat_, q_lon_, NAN, 30.0, &m, 1, &n), UT_ERR_NULL_ARGUMENT);
    EXPECT_EQ(ut_map_candidates(map_, q_lat_, q_lon_, NAN, 30.0, nullptr, 1, &n), UT_ERR_NULL_ARGUMENT);
    EXPECT_EQ(ut_map_candidates(map_, q_lat_, q_lon_, NAN, 30.0, &m, 1, nullptr), UT_ERR_NULL_ARGUMENT);
    EXPECT_EQ(ut_map_candidates(map_, NAN, q_lon_, NAN, 30.0, &m, 1, &n), UT_ERR_NOT_FINITE);
    EXPECT_EQ(ut_map_candidates(map_, 100.0, q_lon_, NAN, 30.0, &m, 1, &n), UT_ERR_LATITUDE_OUT_OF_RANGE);
    EXPECT_EQ(ut_map_candidates(map_, q_lat_, q_lon_, NAN, 0.0, &m, 1, &n), UT_ERR_DISTANCE_NOT_POSITIVE);
}

// Every GeoPackage blob flavour the reader tolerates must give the same answer.
TEST(MapBlobFlavours, AllEncodingsMatchAlike) {
    using ut_test::BlobOptions;
    using ut_test::Dims;
    using ut_test::Envelope;
    std::vector<BlobOptions> flavours;
    for (Envelope env : {Envelope::kNone, Envelope::kXY, Envelope::kXYZ, Envelope::kXYM, Envelope::kXYZM})
        for (Dims dims : {Dims::kXY, Dims::kXYZ, Dims::kXYM, Dims::kXYZM})
            for (int order = 0; order < 4; ++order) {
                BlobOptions o;
                o.envelope = env;
                o.dims = dims;
                o.big_endian_header = (order & 1) != 0;
                o.big_endian_wkb = (order & 2) != 0;
                flavours.push_back(o);
            }
    BlobOptions ewkb;
    ewkb.dims = Dims::kXYZM;
    ewkb.ewkb_type = true;
    flavours.push_back(ewkb);

    ut_test::TempDir dir;
    TestArc a = north_south_street(true);
    a.points.insert(a.points.begin() + 1, {kLon + 0.0001, kLat + 0.005});
    ut_match reference{};
    for (size_t i = 0; i < flavours.size(); ++i) {
        ut_test::MapOptions o;
        o.blob = flavours[i];
        const std::string path = dir.file("flavour.gpkg");
        ASSERT_EQ(ut_test::write_test_map(path, {a}, o), "");
        ut_map *map = nullptr;
        ASSERT_EQ(ut_map_open(path.c_str(), &map), UT_OK) << "flavour " << i;
        ut_match m;
        ASSERT_EQ(ut_map_match(map, 60.173, kLon + 0.0002, 30.0, 50.0, &m), UT_OK);
        ut_map_close(map);
        if (i == 0) reference = m;
        EXPECT_EQ(std::memcmp(&m, &reference, sizeof m), 0) << "flavour " << i;
    }
}

}  // namespace
