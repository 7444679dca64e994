// ut_map_open: every status, with hand-made GeoPackage files.
#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "map/map_test_util.hpp"
#include "urbantrench/ut.h"

namespace {

using ut_test::LonLatDeg;
using ut_test::MapOptions;
using ut_test::TestArc;

constexpr double kLat = 60.17, kLon = 24.94;

std::vector<TestArc> one_arc() {
    TestArc a;
    a.arc_id = 42;
    a.source_id = 4242;
    a.points = {{kLon, kLat}, {kLon, kLat + 0.001}, {kLon + 0.001, kLat + 0.002}};
    return {a};
}

class MapOpen : public ::testing::Test {
  protected:
    ut_status open_with(const std::vector<TestArc> &arcs, const MapOptions &options) {
        const std::string path = dir_.file("map.gpkg");
        const std::string err = ut_test::write_test_map(path, arcs, options);
        EXPECT_EQ(err, "");
        return open_path(path);
    }
    ut_status open_path(const std::string &path) {
        ut_map_close(map_);
        map_ = reinterpret_cast<ut_map *>(this);  // must be reset to NULL on failure
        const ut_status s = ut_map_open(path.c_str(), &map_);
        if (s != UT_OK) {
            EXPECT_EQ(map_, nullptr);
        }
        return s;
    }
    void TearDown() override { ut_map_close(map_); }

    ut_test::TempDir dir_;
    ut_map *map_ = nullptr;
};

TEST_F(MapOpen, ValidMapOpensAndReportsInfo) {
    ASSERT_EQ(open_with(one_arc(), {}), UT_OK);
    ut_map_info info;
    ASSERT_EQ(ut_map_info_get(map_, &info), UT_OK);
    EXPECT_EQ(info.num_arcs, 1);
    EXPECT_EQ(info.layout_version_major, 1);
    EXPECT_EQ(info.layout_version_minor, 0);
    EXPECT_DOUBLE_EQ(info.min_lat_deg, kLat);
    EXPECT_DOUBLE_EQ(info.max_lat_deg, kLat + 0.002);
    EXPECT_DOUBLE_EQ(info.min_lon_deg, kLon);
    EXPECT_DOUBLE_EQ(info.max_lon_deg, kLon + 0.001);
}

TEST_F(MapOpen, NullArguments) {
    EXPECT_EQ(ut_map_open(nullptr, &map_), UT_ERR_NULL_ARGUMENT);
    EXPECT_EQ(map_, nullptr);
    EXPECT_EQ(ut_map_open("x.gpkg", nullptr), UT_ERR_NULL_ARGUMENT);
    ut_map_info info;
    EXPECT_EQ(ut_map_info_get(nullptr, &info), UT_ERR_NULL_ARGUMENT);
    ut_map_close(nullptr);  // accepted and ignored
}

TEST_F(MapOpen, MissingFileIsNotFoundAndNotCreated) {
    const std::string path = dir_.file("absent.gpkg");
    EXPECT_EQ(open_path(path), UT_ERR_MAP_NOT_FOUND);
    EXPECT_FALSE(std::filesystem::exists(path));
}

TEST_F(MapOpen, DirectoryIsNotFound) {
    EXPECT_EQ(open_path(dir_.file("")), UT_ERR_MAP_NOT_FOUND);
}

TEST_F(MapOpen, MapLockedByAWriterIsNotFound) {
    const std::string path = dir_.file("map.gpkg");
    ASSERT_EQ(ut_test::write_test_map(path, one_arc(), {}), "");
    sqlite3 *writer = nullptr;
    ASSERT_EQ(sqlite3_open(path.c_str(), &writer), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(writer, "BEGIN EXCLUSIVE", nullptr, nullptr, nullptr), SQLITE_OK);
    EXPECT_EQ(open_path(path), UT_ERR_MAP_NOT_FOUND);  // after the 2 s busy timeout
    sqlite3_exec(writer, "ROLLBACK", nullptr, nullptr, nullptr);
    sqlite3_close(writer);
    EXPECT_EQ(open_path(path), UT_OK);
}

TEST_F(MapOpen, TextFileIsNotGeoPackage) {
    const std::string path = dir_.file("notes.gpkg");
    std::ofstream(path) << "This is not a database, just a few lines of text that are long enough\n"
                        << std::string(2000, 'x') << "\n";
    EXPECT_EQ(open_path(path), UT_ERR_MAP_NOT_GEOPACKAGE);
}

TEST_F(MapOpen, EmptyFileIsNotGeoPackage) {
    const std::string path = dir_.file("empty.gpkg");
    std::ofstream{path};
    EXPECT_EQ(open_path(path), UT_ERR_MAP_NOT_GEOPACKAGE);
}

TEST_F(MapOpen, PlainSqliteWithoutGpkgTablesIsNotGeoPackage) {
    MapOptions o;
    o.gpkg_application_id = false;
    o.gpkg_core_tables = false;
    o.project_tables = false;
    o.extra_sql = {"CREATE TABLE things (a INTEGER)", "INSERT INTO things VALUES (1)"};
    EXPECT_EQ(open_with({}, o), UT_ERR_MAP_NOT_GEOPACKAGE);
}

TEST_F(MapOpen, PlainSqliteWithProjectTablesButNoGpkgMarkIsNotGeoPackage) {
    MapOptions o;
    o.gpkg_application_id = false;
    o.gpkg_core_tables = false;
    EXPECT_EQ(open_with(one_arc(), o), UT_ERR_MAP_NOT_GEOPACKAGE);
}

TEST_F(MapOpen, GpkgContentsWithoutApplicationIdIsAccepted) {
    MapOptions o;
    o.gpkg_application_id = false;
    EXPECT_EQ(open_with(one_arc(), o), UT_OK);
}

TEST_F(MapOpen, GeoPackageWithoutProjectTablesIsCorrupt) {
    MapOptions o;
    o.project_tables = false;
    EXPECT_EQ(open_with({}, o), UT_ERR_MAP_CORRUPT);
}

TEST_F(MapOpen, WrongMajorVersion) {
    MapOptions o;
    o.layout_major = "2";
    EXPECT_EQ(open_with(one_arc(), o), UT_ERR_MAP_VERSION);
    o.layout_major = "0";
    EXPECT_EQ(open_with(one_arc(), o), UT_ERR_MAP_VERSION);
}

TEST_F(MapOpen, WrongMajorIsReportedBeforeMissingColumns) {
    MapOptions o;
    o.layout_major = "2";
    o.extra_sql = {"ALTER TABLE ut_arcs DROP COLUMN road_class"};
    EXPECT_EQ(open_with(one_arc(), o), UT_ERR_MAP_VERSION);
}

TEST_F(MapOpen, NewerMinorVersionIsAccepted) {
    MapOptions o;
    o.layout_minor = "7";
    o.extra_sql = {"ALTER TABLE ut_arcs ADD COLUMN surface TEXT", "CREATE TABLE ut_future (x INTEGER)"};
    ASSERT_EQ(open_with(one_arc(), o), UT_OK);
    ut_map_info info;
    ASSERT_EQ(ut_map_info_get(map_, &info), UT_OK);
    EXPECT_EQ(info.layout_version_minor, 7);
}

TEST_F(MapOpen, MissingOrMalformedVersionIsCorrupt) {
    MapOptions o;
    o.layout_major = "";
    EXPECT_EQ(open_with(one_arc(), o), UT_ERR_MAP_CORRUPT);
    o.layout_major = "one";
    EXPECT_EQ(open_with(one_arc(), o), UT_ERR_MAP_CORRUPT);
    o.layout_major = "1";
    o.layout_minor = "";
    EXPECT_EQ(open_with(one_arc(), o), UT_ERR_MAP_CORRUPT);
    o.layout_minor = "0.5";
    EXPECT_EQ(open_with(one_arc(), o), UT_ERR_MAP_CORRUPT);
}

TEST_F(MapOpen, MissingColumnIsCorrupt) {
    MapOptions o;
    o.extra_sql = {"ALTER TABLE ut_arcs DROP COLUMN road_class"};
    EXPECT_EQ(open_with(one_arc(), o), UT_ERR_MAP_CORRUPT);
}

TEST_F(MapOpen, MissingColumnInAnotherProjectTableIsCorrupt) {
    MapOptions o;
    o.extra_sql = {"ALTER TABLE ut_inputs DROP COLUMN sha256"};
    EXPECT_EQ(open_with(one_arc(), o), UT_ERR_MAP_CORRUPT);
}

TEST_F(MapOpen, MissingTableIsCorrupt) {
    MapOptions o;
    o.extra_sql = {"DROP TABLE ut_inputs"};
    EXPECT_EQ(open_with(one_arc(), o), UT_ERR_MAP_CORRUPT);
}

TEST_F(MapOpen, NoArcsIsEmpty) {
    EXPECT_EQ(open_with({}, {}), UT_ERR_MAP_EMPTY);
}

TEST_F(MapOpen, OutOfRangeAttributesAreCorrupt) {
    // The schema's CHECK constraints are bypassed on purpose to see the reader enforce them.
    for (const char *sql :
         {"UPDATE ut_arcs SET w_left_m = 0", "UPDATE ut_arcs SET h_right_m = -1",
          "UPDATE ut_arcs SET coverage_left = 1.5", "UPDATE ut_arcs SET w_right_spread_m = -0.1",
          "UPDATE ut_arcs SET h_left_m = 'tall'", "UPDATE ut_arcs SET source_id = 1.5"}) {
        MapOptions o;
        o.extra_sql = {"PRAGMA ignore_check_constraints = ON", sql};
        EXPECT_EQ(open_with(one_arc(), o), UT_ERR_MAP_CORRUPT) << sql;
    }
}

// Each broken blob is its own case; all must be refused as corrupt.
std::vector<std::pair<std::string, std::vector<uint8_t>>> broken_blobs() {
    const std::vector<LonLatDeg> pts = {{kLon, kLat}, {kLon, kLat + 0.001}};
    const std::vector<uint8_t> good = ut_test::linestring_blob(pts);
    std::vector<std::pair<std::string, std::vector<uint8_t>>> cases;
    auto add = [&](const std::string &name, std::vector<uint8_t> blob) {
        cases.emplace_back(name, std::move(blob));
    };
    add("truncated header", std::vector<uint8_t>(good.begin(), good.begin() + 6));
    add("truncated envelope", std::vector<uint8_t>(good.begin(), good.begin() + 20));
    add("truncated points", std::vector<uint8_t>(good.begin(), good.end() - 3));
    std::vector<uint8_t> b = good;
    b.push_back(0);
    add("trailing byte", b);
    b = good;
    b[0] = 'X';
    add("bad magic", b);
    b = good;
    b[2] = 1;
    add("binary version 2", b);
    b = good;
    b[3] = static_cast<uint8_t>(b[3] | 0x20u);
    add("extended type", b);
    b = good;
    b[3] = static_cast<uint8_t>((b[3] & 0xF1u) | (5u << 1));
    add("envelope code 5", b);
    b = good;
    b[3] = static_cast<uint8_t>(b[3] | 0x10u);
    add("empty flag", b);
    b = good;
    b[8 + 32] = 7;
    add("wkb byte order 7", b);
    b = good;
    b[8 + 32 + 1] = 1;  // type 2 -> 1: a Point
    add("point", b);
    b = good;
    b[8 + 32 + 1] = 5;  // MultiLineString
    add("multilinestring", b);
    b = good;
    b[8 + 32 + 5] = 0xFF;  // huge point count
    b[8 + 32 + 8] = 0x7F;
    add("huge point count", b);
    add("one point", ut_test::linestring_blob({{kLon, kLat}}));
    add("all points equal", ut_test::linestring_blob({{kLon, kLat}, {kLon, kLat}}));
    add("latitude 95", ut_test::linestring_blob({{kLon, 95.0}, {kLon, kLat}}));
    add("nan longitude", ut_test::linestring_blob({{std::nan(""), kLat}, {kLon, kLat}}));
    ut_test::BlobOptions mercator;
    mercator.srs_id = 3857;
    add("srs 3857", ut_test::linestring_blob(pts, mercator));
    add("not a blob at all", {'h', 'e', 'l', 'l', 'o'});
    return cases;
}

TEST_F(MapOpen, BrokenGeometryBlobsAreCorrupt) {
    for (const auto &[name, blob] : broken_blobs()) {
        std::vector<TestArc> arcs = one_arc();
        arcs.push_back(arcs[0]);
        arcs[1].arc_id = 43;
        arcs[1].blob = blob;
        EXPECT_EQ(open_with(arcs, {}), UT_ERR_MAP_CORRUPT) << name;
    }
}

TEST_F(MapOpen, GeometryAsTextIsCorrupt) {
    MapOptions o;
    o.extra_sql = {"UPDATE ut_arcs SET geom = 'LINESTRING(24.94 60.17, 24.94 60.18)'"};
    EXPECT_EQ(open_with(one_arc(), o), UT_ERR_MAP_CORRUPT);
}

}  // namespace
