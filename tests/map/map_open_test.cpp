// ut_map_open: every status, with hand-made GeoPackage files.
#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "map/map_data.hpp"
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

// The ridge columns of layout 1.3 are optional: a 1.2 map has neither, and the SDK does not
// read them (a value it would refuse as a height is no concern of it). Any other column of
// ut_arcs stays required (MissingColumnIsCorrupt).
TEST_F(MapOpen, MapWithoutTheOptionalRidgeColumnsOpens) {
    MapOptions o;
    o.layout_minor = "2";
    o.extra_sql = {"ALTER TABLE ut_arcs DROP COLUMN ridge_left_m",
                   "ALTER TABLE ut_arcs DROP COLUMN ridge_right_m"};
    ASSERT_EQ(open_with(one_arc(), o), UT_OK);
    o.layout_minor = "3";
    o.extra_sql = {"UPDATE ut_arcs SET ridge_left_m = 14.5, ridge_right_m = NULL"};
    EXPECT_EQ(open_with(one_arc(), o), UT_OK);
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

namespace {

// ut_arcs rebuilt without its constraints, as a file from another writer could be.
std::vector<std::string> arcs_without_constraints() {
    return {"CREATE TABLE loose AS SELECT * FROM ut_arcs", "DROP TABLE ut_arcs",
            "ALTER TABLE loose RENAME TO ut_arcs"};
}

// Opens path in a child process so that a blocking open() shows up as the child killed by
// its alarm instead of a hung test. Returns "" when the child got expected, else what it did.
std::string open_in_child(const std::string &path, ut_status expected) {
    const pid_t child = fork();
    if (child < 0) return "fork failed";
    if (child == 0) {
        alarm(10);
        ut_map *map = nullptr;
        const ut_status s = ut_map_open(path.c_str(), &map);
        ut_map_close(map);
        _exit(s == expected && (s != UT_OK) == (map == nullptr) ? 0 : 1);
    }
    int status = 0;
    if (waitpid(child, &status, 0) != child) return "waitpid failed";
    if (!WIFEXITED(status)) return "ut_map_open blocked (killed by signal " + std::to_string(WTERMSIG(status)) + ")";
    return WEXITSTATUS(status) == 0 ? "" : "another status";
}

TEST_F(MapOpen, FifoIsNotFoundAndDoesNotBlock) {
    const std::string path = dir_.file("map.gpkg");
    ASSERT_EQ(mkfifo(path.c_str(), 0600), 0);
    EXPECT_EQ(open_in_child(path, UT_ERR_MAP_NOT_FOUND), "");
    // And with a writer holding the other end.
    const int fd = ::open(path.c_str(), O_RDWR | O_NONBLOCK);
    ASSERT_GE(fd, 0);
    EXPECT_EQ(open_path(path), UT_ERR_MAP_NOT_FOUND);
    ::close(fd);
}

TEST_F(MapOpen, DevicesAreNotFound) {
    EXPECT_EQ(open_path("/dev/null"), UT_ERR_MAP_NOT_FOUND);
    EXPECT_EQ(open_path("/dev/zero"), UT_ERR_MAP_NOT_FOUND);
}

TEST_F(MapOpen, SymlinkToAMapOpensAndToAFifoDoesNot) {
    const std::string path = dir_.file("map.gpkg"), link = dir_.file("link.gpkg");
    ASSERT_EQ(ut_test::write_test_map(path, one_arc(), {}), "");
    ASSERT_EQ(symlink(path.c_str(), link.c_str()), 0);
    EXPECT_EQ(open_path(link), UT_OK);
    const std::string fifo = dir_.file("fifo"), fifo_link = dir_.file("fifo.gpkg");
    ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
    ASSERT_EQ(symlink(fifo.c_str(), fifo_link.c_str()), 0);
    EXPECT_EQ(open_in_child(fifo_link, UT_ERR_MAP_NOT_FOUND), "");
}

TEST_F(MapOpen, FifoAsJournalIsNotFoundAndDoesNotBlock) {
    const std::string path = dir_.file("map.gpkg");
    ASSERT_EQ(ut_test::write_test_map(path, one_arc(), {}), "");
    ASSERT_EQ(mkfifo((path + "-journal").c_str(), 0600), 0);
    EXPECT_EQ(open_in_child(path, UT_ERR_MAP_NOT_FOUND), "");
}

std::string file_bytes(const std::string &path) {
    return ut_test::read_text_file(path);
}

// A writer that died mid-transaction: a copy of the map and its journal taken while the
// transaction has spilled part of its change into the file.
void make_hot_journal(const std::string &path, const std::string &hot) {
    sqlite3 *writer = nullptr;
    ASSERT_EQ(sqlite3_open(path.c_str(), &writer), SQLITE_OK);
    const char *sql =
        "PRAGMA cache_size = 10; BEGIN; DELETE FROM ut_arcs; "
        "CREATE TABLE padding (b BLOB); "
        "WITH RECURSIVE n(i) AS (SELECT 1 UNION ALL SELECT i + 1 FROM n WHERE i < 400) "
        "INSERT INTO padding SELECT randomblob(3000) FROM n;";
    ASSERT_EQ(sqlite3_exec(writer, sql, nullptr, nullptr, nullptr), SQLITE_OK) << sqlite3_errmsg(writer);
    ASSERT_TRUE(std::filesystem::exists(path + "-journal"));
    std::filesystem::copy_file(path, hot);
    std::filesystem::copy_file(path + "-journal", hot + "-journal");
    sqlite3_exec(writer, "ROLLBACK", nullptr, nullptr, nullptr);
    sqlite3_close(writer);
}

TEST_F(MapOpen, HotJournalReadsTheCommittedStateAndLeavesTheFilesAlone) {
    const std::string path = dir_.file("map.gpkg"), hot = dir_.file("hot.gpkg");
    ASSERT_EQ(ut_test::write_test_map(path, one_arc(), {}), "");
    make_hot_journal(path, hot);
    // The premise: the file alone (its journal ignored) no longer holds the committed arcs.
    {
        sqlite3 *raw = nullptr;
        ASSERT_EQ(sqlite3_open_v2(("file:" + hot + "?immutable=1").c_str(), &raw,
                                  SQLITE_OPEN_READONLY | SQLITE_OPEN_URI, nullptr),
                  SQLITE_OK);
        sqlite3_stmt *st = nullptr;
        int rc = sqlite3_prepare_v2(raw, "SELECT count(*) FROM ut_arcs", -1, &st, nullptr);
        if (rc == SQLITE_OK) rc = sqlite3_step(st);
        EXPECT_FALSE(rc == SQLITE_ROW && sqlite3_column_int(st, 0) == 1) << "the journal was not needed";
        sqlite3_finalize(st);
        sqlite3_close(raw);
    }
    const std::string map_before = file_bytes(hot), journal_before = file_bytes(hot + "-journal");
    ASSERT_EQ(open_path(hot), UT_OK);
    ut_map_info info;
    ASSERT_EQ(ut_map_info_get(map_, &info), UT_OK);
    EXPECT_EQ(info.num_arcs, 1);
    ut_match m;
    ASSERT_EQ(ut_map_match(map_, kLat + 0.0005, kLon, NAN, 10.0, &m), UT_OK);
    EXPECT_EQ(m.arc_id, 42);
    EXPECT_EQ(file_bytes(hot), map_before);
    EXPECT_EQ(file_bytes(hot + "-journal"), journal_before);
}

TEST_F(MapOpen, DuplicateArcIdIsCorrupt) {
    std::vector<TestArc> arcs = one_arc();
    arcs.push_back(arcs[0]);
    arcs[1].arc_id = 43;
    MapOptions o;
    o.extra_sql = arcs_without_constraints();
    EXPECT_EQ(open_with(arcs, o), UT_OK);  // the rebuilt table itself is fine
    o.extra_sql.push_back("UPDATE ut_arcs SET arc_id = 42");
    EXPECT_EQ(open_with(arcs, o), UT_ERR_MAP_CORRUPT);
}

TEST_F(MapOpen, OutOfRangeCountsLengthsAndSourcesAreCorrupt) {
    for (const char *sql :
         {"UPDATE ut_arcs SET length_m = -5", "UPDATE ut_arcs SET length_m = 0",
          "UPDATE ut_arcs SET length_m = 'long'", "UPDATE ut_arcs SET length_m = NULL",
          "UPDATE ut_arcs SET stations = 0", "UPDATE ut_arcs SET stations = -10",
          "UPDATE ut_arcs SET stations = 10.5", "UPDATE ut_arcs SET stations_left = -1",
          "UPDATE ut_arcs SET stations_right = -3", "UPDATE ut_arcs SET stations_inside = -1",
          "UPDATE ut_arcs SET stations_left = 11", "UPDATE ut_arcs SET stations_inside = 11",
          "UPDATE ut_arcs SET stations_inside = 2",  // 9 left hits of 10 - 2 cast stations
          "UPDATE ut_arcs SET stations_right = NULL", "UPDATE ut_arcs SET h_right_source = ''", "UPDATE ut_arcs SET h_right_source = NULL",
          "UPDATE ut_arcs SET h_left_source = 3", "UPDATE ut_arcs SET name = x'00ff'",
          "UPDATE ut_arcs SET road_class = x'01'"}) {
        MapOptions o;
        o.extra_sql = arcs_without_constraints();
        o.extra_sql.push_back(sql);
        EXPECT_EQ(open_with(one_arc(), o), UT_ERR_MAP_CORRUPT) << sql;
    }
    // And the edges of the ranges are accepted.
    for (const char *sql : {"UPDATE ut_arcs SET stations = 1, stations_left = 1, stations_right = 0",
                            "UPDATE ut_arcs SET stations_inside = 1", "UPDATE ut_arcs SET name = NULL",
                            "UPDATE ut_arcs SET h_left_source = 'parts', h_right_source = 'none'",
                            "UPDATE ut_arcs SET h_left_source = 'citygml'",
                            // A source a later minor may add (schema/README.md): not corrupt.
                            "UPDATE ut_arcs SET h_left_source = 'guessed'",
                            "UPDATE ut_arcs SET length_m = 1e-3"}) {
        MapOptions o;
        o.extra_sql = arcs_without_constraints();
        o.extra_sql.push_back(sql);
        EXPECT_EQ(open_with(one_arc(), o), UT_OK) << sql;
    }
}

// Points due north of (kLat, kLon), spaced by step_m along the meridian.
std::vector<LonLatDeg> northward(int count, double step_m) {
    std::vector<LonLatDeg> points;
    for (int i = 0; i < count; ++i)
        points.push_back({kLon, kLat + ut_test::north_deg(kLat, step_m * i)});
    return points;
}

TEST_F(MapOpen, ArcsBeyondTheSizeLimitsAreCorrupt) {
    TestArc a = one_arc()[0];
    a.points = {{-179.0, -80.0}, {179.0, 80.0}};  // across the globe
    EXPECT_EQ(open_with({a}, {}), UT_ERR_MAP_CORRUPT);
    a.points = northward(2, 5100.0);  // one segment over 5 km
    EXPECT_EQ(open_with({a}, {}), UT_ERR_MAP_CORRUPT);
    a.points = northward(2, 4900.0);
    EXPECT_EQ(open_with({a}, {}), UT_OK);
    a.points = northward(12, 4600.0);  // 50.6 km in 11 segments
    EXPECT_EQ(open_with({a}, {}), UT_ERR_MAP_CORRUPT);
    a.points = northward(11, 4900.0);  // 49 km
    EXPECT_EQ(open_with({a}, {}), UT_OK);
    a.points = northward(10001, 1.0);
    EXPECT_EQ(open_with({a}, {}), UT_ERR_MAP_CORRUPT);
    a.points = northward(10000, 1.0);
    EXPECT_EQ(open_with({a}, {}), UT_OK);
}

// The documented bound on one arc's index: an arc at every limit at once, its ten
// segments of 4.99 km each as diagonal as can be (a segment is copied into every 100 m
// cell of its bounding box: about 37 x 37 cells each), costs under 1 MB.
TEST_F(MapOpen, AnArcAtTheLimitsCostsUnderOneMegabyteOfIndex) {
    for (bool zigzag : {false, true}) {
        TestArc a = one_arc()[0];
        a.points.clear();
        double north_m = 0.0, east_m = 0.0;
        const double leg_m = 4990.0 / std::sqrt(2.0);
        for (int i = 0; i <= 10; ++i) {
            a.points.push_back({kLon + ut_test::east_deg(kLat, east_m), kLat + ut_test::north_deg(kLat, north_m)});
            north_m += leg_m;
            east_m += zigzag && i % 2 == 1 ? -leg_m : leg_m;
        }
        const std::string path = dir_.file(zigzag ? "zigzag.gpkg" : "diagonal.gpkg");
        ASSERT_EQ(ut_test::write_test_map(path, {a}), "");
        ut::map::MapData data;
        ASSERT_EQ(ut::map::read_map_file(path.c_str(), &data), UT_OK);
        ut::map::build_index(&data);
        const double index_bytes = static_cast<double>(data.grid.segments.size() * sizeof(ut::map::CellSegment));
        EXPECT_LT(index_bytes, 1.0e6) << (zigzag ? "zigzag" : "diagonal");
        EXPECT_GT(data.grid.segments.size(), 10u * 30u * 30u);  // the premise: large boxes
    }
}

}  // namespace
