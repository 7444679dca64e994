// Optional: a map written by utrench-extract from the real Helsinki extract, opened by
// the SDK and matched against the brute force. Skips when the data or the extractor's
// run is unavailable; the extractor's own tests judge the extractor.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <random>

#include <gtest/gtest.h>

#include "map/gpkg_test_reader.hpp"
#include "map/map_bruteforce.hpp"
#include "map/map_compare.hpp"
#include "map/map_test_util.hpp"
#include "urbantrench/ut.h"
#include "common/data_dir.hpp"

namespace {

using ut_test::BruteArcResult;
using ut_test::TestArc;

TEST(MapExtracted, HelsinkiMapMatchesLikeTheBruteForce) {
    const std::string data_dir = ut_test::data_dir();
    const std::string pbf = data_dir + "/osm/helsinki-center-2019.osm.pbf";
    if (!std::filesystem::exists(pbf)) GTEST_SKIP() << "no real data at " << pbf << " (set UT_DATA_DIR)";
    ut_test::TempDir dir;
    const std::string map_path = dir.file("helsinki.gpkg");
    const std::string cmd = std::string("\"") + UT_EXTRACT_EXE + "\" --osm \"" + pbf + "\" -o \"" + map_path +
                            "\" --threads 1 -q > \"" + dir.file("extract.log") + "\" 2>&1";
    if (std::system(cmd.c_str()) != 0 || !std::filesystem::exists(map_path))
        FAIL() << "utrench-extract did not produce a map: "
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
    const std::vector<TestArc> arcs = ut_test::read_test_map_arcs(map_path);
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

// The Berlin map of the real drive (the vector tiles of Potsdamer Platz, with --openings so the
// blob carries them) extracted with --blob: the blob's map answers every query at a grid over
// the map memcmp-equal to ut_map_open's, has the same openings, and solves synthetic epochs at
// 40 of its streets bit for bit as the GeoPackage's map.
TEST(MapExtracted, BerlinBlobAnswersAndSolvesAsTheGeoPackage) {
    const std::string tiles = ut_test::data_dir() + "/osm/berlin-potsdamer-2021-tiles/14";
    if (!std::filesystem::exists(tiles)) GTEST_SKIP() << "no real data at " << tiles << " (set UT_DATA_DIR)";
    ut_test::TempDir dir;
    const std::string map_path = dir.file("berlin.gpkg"), blob_path = dir.file("berlin.utb");
    const std::string cmd = std::string("\"") + UT_EXTRACT_EXE + "\" --buildings \"" + tiles + ":building\" --roads \"" +
                            tiles + ":transportation\" --height-field render_height --openings -o \"" + map_path +
                            "\" --blob \"" + blob_path + "\" --threads 1 -q > \"" + dir.file("extract.log") + "\" 2>&1";
    if (std::system(cmd.c_str()) != 0 || !std::filesystem::exists(blob_path))
        FAIL() << "utrench-extract did not produce a map and a blob: " << ut_test::read_text_file(dir.file("extract.log"));
    const std::string bytes = ut_test::read_text_file(blob_path);
    ut_map *file_map = nullptr, *blob_map = nullptr;
    ASSERT_EQ(ut_map_open(map_path.c_str(), &file_map), UT_OK);
    ASSERT_EQ(ut_map_from_blob(bytes.data(), bytes.size(), &blob_map), UT_OK);
    ut_map_info info;
    ASSERT_EQ(ut_map_info_get(file_map, &info), UT_OK);
    EXPECT_GT(info.num_arcs, 500);
    EXPECT_EQ(info.layout_version_minor, 3);  // the extractor writes layout 1.3
    const std::vector<TestArc> arcs = ut_test::read_test_map_arcs(map_path);
    const double lat0 = 0.5 * (info.min_lat_deg + info.max_lat_deg), lon0 = 0.5 * (info.min_lon_deg + info.max_lon_deg);
    const double half_m = 0.5 * (info.max_lat_deg - info.min_lat_deg) * 111000.0;
    ut_test::expect_same_answers(file_map, blob_map, arcs, lat0, lon0, half_m, 100);
    ut_test::expect_same_solves(file_map, blob_map, arcs, 40);
    std::printf("Berlin: %lld arcs, blob %zu bytes (%.1f per arc)\n", static_cast<long long>(info.num_arcs),
                bytes.size(), static_cast<double>(bytes.size()) / static_cast<double>(info.num_arcs));
    ut_map_close(file_map);
    ut_map_close(blob_map);
}

}  // namespace
