// Optional: a map written by utrench-extract from the real Helsinki extract, opened by
// the SDK and matched against the brute force. Skips when the data or the extractor's
// run is unavailable; the extractor's own tests judge the extractor.
#include <sqlite3.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <random>

#include <gtest/gtest.h>

#include "map/map_bruteforce.hpp"
#include "map/map_test_util.hpp"
#include "urbantrench/ut.h"

namespace {

using ut_test::BruteArcResult;
using ut_test::TestArc;

// A GeoPackage LineString decoder of the test's own (both byte orders, any envelope,
// XY/XYZ/XYM/XYZM), so that the arcs compared with come from outside the SDK.
bool decode_linestring(const uint8_t *b, size_t n, std::vector<ut_test::LonLatDeg> *out) {
    auto rd = [&](size_t at, size_t len, bool le, uint64_t *v) {
        if (at + len > n) return false;
        uint64_t r = 0;
        for (size_t i = 0; i < len; ++i) r = (r << 8) | b[at + (le ? len - 1 - i : i)];
        *v = r;
        return true;
    };
    if (n < 8 || b[0] != 'G' || b[1] != 'P') return false;
    const size_t env_bytes[] = {0, 32, 48, 48, 64};
    const unsigned env = (b[3] >> 1) & 7u;
    if (env > 4) return false;
    size_t at = 8 + env_bytes[env];
    if (at >= n) return false;
    const bool le = b[at] == 1;
    uint64_t type = 0, count = 0;
    if (!rd(at + 1, 4, le, &type) || !rd(at + 5, 4, le, &count)) return false;
    const uint64_t dims = 2 + (type / 1000 == 1 || type / 1000 == 2 ? 1 : type / 1000 == 3 ? 2 : 0);
    if (type % 1000 != 2) return false;
    at += 9;
    for (uint64_t i = 0; i < count; ++i) {
        uint64_t x = 0, y = 0;
        if (!rd(at, 8, le, &x) || !rd(at + 8, 8, le, &y)) return false;
        double lon, lat;
        std::memcpy(&lon, &x, 8);
        std::memcpy(&lat, &y, 8);
        out->push_back({lon, lat});
        at += 8 * dims;
    }
    return true;
}

TEST(MapExtracted, HelsinkiMapMatchesLikeTheBruteForce) {
    const char *data_env = std::getenv("UT_DATA_DIR");
    const std::string data_dir = data_env != nullptr && *data_env ? data_env : UT_DATA_DIR;
    const std::string pbf = data_dir + "/osm/helsinki-center-2019.osm.pbf";
    if (!std::filesystem::exists(pbf)) GTEST_SKIP() << "no real data at " << pbf << " (set UT_DATA_DIR)";
    ut_test::TempDir dir;
    const std::string map_path = dir.file("helsinki.gpkg");
    const std::string cmd = std::string("\"") + UT_EXTRACT_EXE + "\" --osm \"" + pbf + "\" -o \"" + map_path +
                            "\" --threads 1 -q > \"" + dir.file("extract.log") + "\" 2>&1";
    if (std::system(cmd.c_str()) != 0 || !std::filesystem::exists(map_path))
        GTEST_SKIP() << "utrench-extract did not produce a map: "
                     << ut_test::read_text_file(dir.file("extract.log"));

    ut_map *map = nullptr;
    ASSERT_EQ(ut_map_open(map_path.c_str(), &map), UT_OK);
    ut_map_info info;
    ASSERT_EQ(ut_map_info_get(map, &info), UT_OK);
    EXPECT_GT(info.num_arcs, 100);
    EXPECT_EQ(info.layout_version_major, 1);
    EXPECT_GT(info.min_lat_deg, 60.1);
    EXPECT_LT(info.max_lat_deg, 60.2);
    EXPECT_GT(info.min_lon_deg, 24.8);
    EXPECT_LT(info.max_lon_deg, 25.1);

    // The arcs as written, read with SQLite directly.
    std::vector<TestArc> arcs;
    sqlite3 *db = nullptr;
    ASSERT_EQ(sqlite3_open_v2(map_path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
    sqlite3_stmt *st = nullptr;
    ASSERT_EQ(sqlite3_prepare_v2(
                  db, "SELECT arc_id, source_id, geom, w_left_m, w_right_m, h_left_m, h_right_m FROM ut_arcs",
                  -1, &st, nullptr),
              SQLITE_OK);
    while (sqlite3_step(st) == SQLITE_ROW) {
        TestArc a;
        a.arc_id = sqlite3_column_int64(st, 0);
        a.source_id = sqlite3_column_int64(st, 1);
        ASSERT_TRUE(decode_linestring(static_cast<const uint8_t *>(sqlite3_column_blob(st, 2)),
                                      static_cast<size_t>(sqlite3_column_bytes(st, 2)), &a.points));
        a.w_left_m = sqlite3_column_double(st, 3);
        a.w_right_m = sqlite3_column_double(st, 4);
        a.h_left_m = sqlite3_column_double(st, 5);
        a.h_right_m = sqlite3_column_double(st, 6);
        arcs.push_back(a);
    }
    sqlite3_finalize(st);
    sqlite3_close(db);
    ASSERT_EQ(static_cast<int64_t>(arcs.size()), info.num_arcs);

    const ut_test::BruteForce brute(arcs);
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> lat(info.min_lat_deg, info.max_lat_deg);
    std::uniform_real_distribution<double> lon(info.min_lon_deg, info.max_lon_deg), heading(0, 360);
    constexpr double kReachM = 30.0;
    int compared = 0;
    for (int i = 0; i < 2000; ++i) {
        const double q_lat = lat(rng), q_lon = lon(rng);
        const double q_heading = i % 2 ? heading(rng) : NAN;
        const std::vector<BruteArcResult> bf = brute.evaluate(q_lat, q_lon, q_heading, kReachM);
        size_t best = bf.size();
        bool edge = false;
        for (size_t k = 0; k < bf.size(); ++k) {
            edge = edge || bf[k].on_edge;
            if (bf[k].distance_m <= kReachM && (best == bf.size() || bf[k].score < bf[best].score)) best = k;
        }
        if (edge) continue;
        ut_match m;
        const ut_status s = ut_map_match(map, q_lat, q_lon, q_heading, kReachM, &m);
        if (best == bf.size()) {
            EXPECT_EQ(s, UT_ERR_MAP_NO_ARC_NEAR);
            continue;
        }
        ASSERT_EQ(s, UT_OK);
        size_t got = bf.size();
        for (size_t k = 0; k < arcs.size(); ++k)
            if (arcs[k].arc_id == m.arc_id) got = k;
        ASSERT_LT(got, bf.size());
        EXPECT_NEAR(bf[got].score, bf[best].score, 1e-3) << "arc " << m.arc_id << " vs " << arcs[best].arc_id;
        EXPECT_NEAR(m.score, bf[got].score, 1e-2);
        EXPECT_EQ(m.source_id, arcs[got].source_id);
        EXPECT_EQ(m.trench.w_left_m, arcs[got].w_left_m);
        EXPECT_EQ(m.trench.h_right_m, arcs[got].h_right_m);
        ++compared;
    }
    EXPECT_GT(compared, 200);
    ut_map_close(map);
}

}  // namespace
