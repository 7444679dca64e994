// ut_map_openings and the reading of ut_openings (layout 1.2, optional): hand-made GeoPackages.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "map/map_test_util.hpp"
#include "urbantrench/ut.h"

namespace {

using ut_test::MapOptions;
using ut_test::TestArc;

constexpr double kLat = 52.51, kLon = 13.37;

std::vector<TestArc> two_arcs() {
    TestArc a, b;
    a.arc_id = 7;
    a.points = {{kLon, kLat}, {kLon, kLat + 0.001}};
    b.arc_id = 9;
    b.points = {{kLon, kLat + 0.001}, {kLon + 0.001, kLat + 0.001}};
    return {a, b};
}

std::string row(int64_t arc, const char *side, double start_m, double end_m) {
    return "INSERT INTO ut_openings (arc_id, side, start_m, end_m, width_m, node, cross_arc_id) VALUES (" +
           std::to_string(arc) + ", '" + side + "', " + std::to_string(start_m) + ", " + std::to_string(end_m) +
           ", " + std::to_string(end_m - start_m) + ", 'last', 9)";
}

// The table without its CHECKs, so that rows the schema refuses can be written.
const char *kLooseTable =
    "DROP TABLE ut_openings; CREATE TABLE ut_openings (fid INTEGER PRIMARY KEY, arc_id INTEGER, side TEXT, "
    "start_m REAL, end_m REAL, width_m REAL, node TEXT, cross_arc_id INTEGER)";

class MapOpenings : public ::testing::Test {
  protected:
    ut_status open_with(const std::vector<std::string> &sql, const std::string &minor = "2") {
        MapOptions o;
        o.layout_minor = minor;
        o.extra_sql = sql;
        const std::string path = dir_.file("map.gpkg");
        EXPECT_EQ(ut_test::write_test_map(path, two_arcs(), o), "");
        ut_map_close(map_);
        map_ = nullptr;
        return ut_map_open(path.c_str(), &map_);
    }
    void TearDown() override { ut_map_close(map_); }
    ut_test::TempDir dir_;
    ut_map *map_ = nullptr;
};

}  // namespace

TEST_F(MapOpenings, ReadsAnArcsOpeningsSortedBySideThenStart) {
    ASSERT_EQ(open_with({row(7, "right", 100.0, 120.0), row(7, "left", 104.0, 118.5), row(7, "left", -12.0, 6.0)}),
              UT_OK);
    ut_opening o[UT_MAX_OPENINGS_PER_ARC];
    size_t n = 99;
    ASSERT_EQ(ut_map_openings(map_, 7, o, UT_MAX_OPENINGS_PER_ARC, &n), UT_OK);
    ASSERT_EQ(n, 3u);
    EXPECT_EQ(o[0].side, +1);
    EXPECT_EQ(o[0].start_m, -12.0);
    EXPECT_EQ(o[0].end_m, 6.0);
    EXPECT_EQ(o[1].side, +1);
    EXPECT_EQ(o[1].start_m, 104.0);
    EXPECT_EQ(o[1].end_m, 118.5);
    EXPECT_EQ(o[2].side, -1);
    EXPECT_EQ(o[2].start_m, 100.0);
    for (size_t k = 0; k < n; ++k) {
        EXPECT_EQ(o[k].reserved0, 0u);
        EXPECT_EQ(o[k].reserved[0], 0.0);
        EXPECT_EQ(o[k].reserved[1], 0.0);
    }
    // capacity 1: the count is still the arc's, one entry written, the next untouched.
    ut_opening few[2] = {};
    few[1].start_m = 77.0;
    ASSERT_EQ(ut_map_openings(map_, 7, few, 1, &n), UT_OK);
    EXPECT_EQ(n, 3u);
    EXPECT_EQ(few[0].start_m, -12.0);
    EXPECT_EQ(few[1].start_m, 77.0);
    ASSERT_EQ(ut_map_openings(map_, 7, nullptr, 0, &n), UT_OK);
    EXPECT_EQ(n, 3u);
    // An arc without openings, and one the map does not have.
    ASSERT_EQ(ut_map_openings(map_, 9, o, UT_MAX_OPENINGS_PER_ARC, &n), UT_OK);
    EXPECT_EQ(n, 0u);
    EXPECT_EQ(ut_map_openings(map_, 8, o, UT_MAX_OPENINGS_PER_ARC, &n), UT_ERR_MAP_NO_ARC_NEAR);
    EXPECT_EQ(ut_map_openings(nullptr, 7, o, 1, &n), UT_ERR_NULL_ARGUMENT);
    EXPECT_EQ(ut_map_openings(map_, 7, o, 1, nullptr), UT_ERR_NULL_ARGUMENT);
    EXPECT_EQ(ut_map_openings(map_, 7, nullptr, 1, &n), UT_ERR_NULL_ARGUMENT);
}

TEST_F(MapOpenings, AMapWithoutTheTableHasNone) {
    // Layout 1.1 and before: no ut_openings table at all.
    ASSERT_EQ(open_with({"DROP TABLE ut_openings"}, "1"), UT_OK);
    ut_opening o[UT_MAX_OPENINGS_PER_ARC];
    size_t n = 99;
    ASSERT_EQ(ut_map_openings(map_, 7, o, UT_MAX_OPENINGS_PER_ARC, &n), UT_OK);
    EXPECT_EQ(n, 0u);
}

TEST_F(MapOpenings, OpeningsOfArcsTheMapDoesNotHaveAreIgnored) {
    ASSERT_EQ(open_with({row(12345, "left", 0.0, 10.0)}), UT_OK);
    size_t n = 99;
    ASSERT_EQ(ut_map_openings(map_, 7, nullptr, 0, &n), UT_OK);
    EXPECT_EQ(n, 0u);
}

TEST_F(MapOpenings, BadRowsMakeTheMapCorrupt) {
    EXPECT_EQ(open_with({kLooseTable, row(7, "left", 10.0, 10.0)}), UT_ERR_MAP_CORRUPT);   // no width
    EXPECT_EQ(open_with({kLooseTable, row(7, "left", 10.0, 5.0)}), UT_ERR_MAP_CORRUPT);    // reversed
    EXPECT_EQ(open_with({kLooseTable, row(7, "up", 0.0, 5.0)}), UT_ERR_MAP_CORRUPT);       // no such side
    EXPECT_EQ(open_with({kLooseTable, row(7, "left", 0.0, 600.0)}), UT_ERR_MAP_CORRUPT);   // over 500 m wide
    EXPECT_EQ(open_with({kLooseTable, row(7, "left", -700.0, -650.0)}), UT_ERR_MAP_CORRUPT);  // far before
    EXPECT_EQ(open_with({kLooseTable, "INSERT INTO ut_openings (arc_id, side, start_m, end_m) VALUES (7, 'left', "
                                      "'a', 3)"}),
              UT_ERR_MAP_CORRUPT);  // not a number
    std::vector<std::string> many = {kLooseTable};
    for (int k = 0; k <= UT_MAX_OPENINGS_PER_ARC; ++k) many.push_back(row(7, "left", k, k + 1.0));
    EXPECT_EQ(open_with(many), UT_ERR_MAP_CORRUPT);
    many.pop_back();
    EXPECT_EQ(open_with(many), UT_OK);  // exactly UT_MAX_OPENINGS_PER_ARC
    // Present but without a column of the schema.
    EXPECT_EQ(open_with({"ALTER TABLE ut_openings DROP COLUMN cross_arc_id"}), UT_ERR_MAP_CORRUPT);
}

TEST(MapOpeningsFromArcs, AMapFromArcsHasNone) {
    const double line[] = {kLon, kLat, kLon, kLat + 0.001};
    ut_arc a = {};
    a.arc_id = 1;
    a.trench = {9.0, 9.0, 20.0, 20.0};
    a.lon_lat_deg = line;
    a.num_vertices = 2;
    ut_map *map = nullptr;
    ASSERT_EQ(ut_map_from_arcs(&a, 1, &map), UT_OK);
    size_t n = 99;
    EXPECT_EQ(ut_map_openings(map, 1, nullptr, 0, &n), UT_OK);
    EXPECT_EQ(n, 0u);
    ut_map_close(map);
}
