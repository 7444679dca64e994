// The input-validation layer on its own: on-Earth test, distances, the bulk of the
// vertices, min_height parsing, stable arc ids. Answers worked by hand (or, for the
// SHA-256 bits, by Python's hashlib).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "arc_ids.hpp"
#include "attributes.hpp"
#include "urbantrench/extract/extract.hpp"
#include "validate.hpp"

namespace ux = ut::extract;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTolDistanceM = 1e-6;
const double kOneDegreeM = ux::kEarthRadiusM * kPi / 180.0;  // 111195.08 m

}  // namespace

TEST(OnEarth, RangesAndNonFinite) {
    EXPECT_TRUE(ux::on_earth(24.94, 60.17));
    EXPECT_TRUE(ux::on_earth(180.0, 90.0));
    EXPECT_TRUE(ux::on_earth(-180.0, -90.0));
    EXPECT_FALSE(ux::on_earth(-222.0, 52.3));
    EXPECT_FALSE(ux::on_earth(15.0, 95.0));
    EXPECT_FALSE(ux::on_earth(500000.0, 5800000.0));  // metres taken for degrees
    EXPECT_FALSE(ux::on_earth(std::nan(""), 0.0));
    EXPECT_FALSE(ux::on_earth(0.0, HUGE_VAL));
}

TEST(GreatCircle, MeridianDegreeAndQuarterOfTheEquator) {
    EXPECT_NEAR(ux::great_circle_m({24.94, 60.0}, {24.94, 61.0}), kOneDegreeM, kTolDistanceM);
    EXPECT_NEAR(ux::great_circle_m({0.0, 0.0}, {90.0, 0.0}), 90.0 * kOneDegreeM, 1e-3);
    EXPECT_NEAR(ux::great_circle_m({179.5, 0.0}, {-179.5, 0.0}), kOneDegreeM, kTolDistanceM);
    EXPECT_EQ(ux::great_circle_m({10.0, 50.0}, {10.0, 50.0}), 0.0);
}

TEST(BulkExtent, OneStrayVertexMovesNeitherTheCentreNorTheBulk) {
    // 19 vertices along a meridian at 60.00, 60.01, ..., 60.18 deg and one at the equator.
    std::vector<ux::LonLat> pts;
    for (int k = 0; k <= 18; ++k) pts.push_back({24.94, 60.0 + 0.01 * k});
    pts.push_back({24.94, 0.0});
    const ux::BulkExtent b = ux::bulk_extent(pts);
    EXPECT_EQ(b.points, 20u);
    EXPECT_DOUBLE_EQ(b.centre.lon_deg, 24.94);
    // Median of 20 latitudes: between the 10th and 11th, 60.08 and 60.09.
    EXPECT_NEAR(b.centre.lat_deg, 60.085, 1e-12);
    // Distances come in pairs 0.005, 0.015, ..., 0.085 deg (18 of them), then 0.095 deg and
    // the stray one: the 10th and 11th are 0.045 and 0.055 deg.
    EXPECT_NEAR(b.median_distance_m, 0.05 * kOneDegreeM, 1e-6);
    EXPECT_DOUBLE_EQ(b.far_limit_m, ux::kMinFarLimitM);  // 10 x 5.56 km is below the floor
    EXPECT_GT(ux::great_circle_m(b.centre, pts.back()), b.far_limit_m);
    // 90 % of the 19 near points = 18 of them within the radius: 0.085 deg.
    EXPECT_NEAR(b.bulk_radius_m, 0.085 * kOneDegreeM, 1e-6);
}

TEST(BulkExtent, WideDataRaisesTheFarLimit) {
    std::vector<ux::LonLat> pts;
    for (int k = 0; k <= 10; ++k) pts.push_back({10.0, 40.0 + 0.2 * k});  // 2 deg of latitude
    const ux::BulkExtent b = ux::bulk_extent(pts);
    EXPECT_NEAR(b.centre.lat_deg, 41.0, 1e-12);
    // Distances 0, 0.2, 0.2, ..., 1.0, 1.0 deg: the median (6th) is 0.6 deg, the far limit
    // 6 deg; 90 % of 11 -> 10 points within 1.0 deg.
    EXPECT_NEAR(b.median_distance_m, 0.6 * kOneDegreeM, 1e-6);
    EXPECT_NEAR(b.far_limit_m, ux::kFarFactor * 0.6 * kOneDegreeM, 1e-5);
    EXPECT_NEAR(b.bulk_radius_m, kOneDegreeM, 1e-6);
}

TEST(BulkExtent, AcrossTheAntimeridianTheCentreStaysThere) {
    const ux::BulkExtent b = ux::bulk_extent({{179.9, -16.0}, {-179.9, -16.0}, {179.95, -16.0}});
    // Relative to 179.9: 0, +0.2, +0.05 -> median +0.05 (not the 0 deg of a naive median).
    EXPECT_NEAR(b.centre.lon_deg, 179.95, 1e-9);
}

TEST(BulkExtent, FourVerticesOneOfThemAStray) {
    // The road of the extent tests: three vertices 50 m apart and one 7,000 km away.
    const ux::BulkExtent b = ux::bulk_extent({{15.0, 52.35}, {15.0, 52.3505}, {-99.0, 38.5}, {15.0, 52.351}});
    EXPECT_NEAR(b.centre.lon_deg, 15.0, 1e-12);
    EXPECT_LT(b.far_limit_m, 150e3);
    EXPECT_GT(ux::great_circle_m(b.centre, {-99.0, 38.5}), b.far_limit_m);
    EXPECT_LT(b.bulk_radius_m, 100.0);
}

TEST(BulkExtent, EmptyIsAnError) {
    EXPECT_THROW(ux::bulk_extent({}), ux::Error);
}

TEST(ParseMinHeight, ZeroIsAValidBottom) {
    double h = -1;
    EXPECT_TRUE(ux::parse_min_height_m("0", h));
    EXPECT_EQ(h, 0.0);
    EXPECT_TRUE(ux::parse_min_height_m("3.5 m", h));
    EXPECT_EQ(h, 3.5);
    EXPECT_TRUE(ux::parse_min_height_m("10'", h));
    EXPECT_DOUBLE_EQ(h, 3.048);
    for (const char *bad : {"", "-1", "ground", "1e3", "2000", "nan"}) EXPECT_FALSE(ux::parse_min_height_m(bad, h)) << bad;
    EXPECT_FALSE(ux::parse_height_m("0", h));  // a height, unlike a bottom, must be > 0
}

TEST(RoadClasses, ListIsTrimmedAndEmptyItemsDropped) {
    EXPECT_EQ(ux::parse_road_classes(" primary, secondary,,service ,"),
              (std::vector<std::string>{"primary", "secondary", "service"}));
    EXPECT_TRUE(ux::parse_road_classes(", ,").empty());
    EXPECT_TRUE(ux::is_tunnel_value("yes"));
    EXPECT_TRUE(ux::is_tunnel_value("tunnel"));
    EXPECT_TRUE(ux::is_tunnel_value("culvert"));
    for (const char *not_tunnel : {"", "no", "building_passage", "bridge", "ford", " no "})
        EXPECT_FALSE(ux::is_tunnel_value(not_tunnel)) << not_tunnel;
}

namespace {

ux::Arc arc(std::int64_t source_id, std::vector<ux::XY> pts, const std::string &name = "") {
    ux::Arc a;
    a.source_id = source_id;
    a.points = std::move(pts);
    a.name = name;
    return a;
}

}  // namespace

TEST(ArcIds, KeyAndHashBits) {
    const ux::Arc a = arc(7, {{0.0, 0.0}, {100.0, 0.0}});
    EXPECT_EQ(ux::arc_key(a), "7;0,0;10000,0");
    // hashlib.sha256(b"7;0,0;10000,0").hexdigest()[:14] = 717920a07ba3d6, >> 3:
    EXPECT_EQ(ux::arc_id_of_key("7;0,0;10000,0"), 3992481675834490LL);
    EXPECT_LE(ux::arc_id_of_key("anything"), ux::kMaxArcId);
    // Below 1 cm the key (and so the id) does not see a difference.
    EXPECT_EQ(ux::arc_key(arc(7, {{0.001, 0.0}, {100.004, 0.0}})), ux::arc_key(a));
}

TEST(ArcIds, RepeatsTakeTheNextFreeIdWhateverTheOrder) {
    // Two arcs with the same key but different names (one feature id used twice).
    ux::Arc x = arc(7, {{0.0, 0.0}, {100.0, 0.0}}, "X"), y = arc(7, {{0.0, 0.0}, {100.0, 0.0}}, "Y");
    ux::Arc x2 = x, y2 = y;
    ux::assign_stable_arc_ids({&x, &y});
    ux::assign_stable_arc_ids({&y2, &x2});
    const std::int64_t base = 3992481675834490LL;
    EXPECT_EQ(x.arc_id, base);
    EXPECT_EQ(y.arc_id, base + 1);
    EXPECT_EQ(x2.arc_id, x.arc_id);
    EXPECT_EQ(y2.arc_id, y.arc_id);
}

TEST(ArcIds, SplitRoadsGivesTheSameIdsForAnyOrder) {
    // A cross sharing (50, 0), plus a road whose id repeats another's.
    std::vector<ux::Road> roads(3);
    roads[0].source_id = 10;
    roads[0].points = {{0, 0}, {50, 0}, {100, 0}};
    roads[1].source_id = 20;
    roads[1].points = {{50, -50}, {50, 0}, {50, 60}};
    roads[2].source_id = 10;
    roads[2].points = {{0, 200}, {100, 200}};
    std::vector<ux::Road> reversed(roads.rbegin(), roads.rend());
    auto by_id = [](const std::vector<ux::Arc> &arcs) {
        std::map<std::int64_t, std::string> m;
        for (const ux::Arc &a : arcs) m[a.arc_id] = ux::arc_key(a);
        return m;
    };
    const auto a = ux::split_roads(roads), b = ux::split_roads(reversed);
    ASSERT_EQ(a.size(), 5u);
    EXPECT_EQ(by_id(a), by_id(b));
    EXPECT_EQ(by_id(a).size(), 5u);
}
