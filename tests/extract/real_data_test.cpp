// End-to-end runs on the real extracts in UT_DATA_DIR (skipped when absent). They print
// sanity figures and check what must hold for any sensible map of a dense centre.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <map>

#include "urbantrench/extract/extract.hpp"
#include "scene.hpp"
#include "common/data_dir.hpp"

using namespace ut_test;
namespace ux = ut::extract;

namespace {

using ut_test::data_dir;

void check_map(const std::string &path, const ux::Summary &s, const char *label) {
    const auto rows = read_arcs(path);
    ASSERT_EQ(rows.size(), s.arcs);
    size_t both = 0;
    std::map<std::string, long> sources;
    for (const auto &r : rows) {
        ASSERT_GT(r.length_m, 0.0);
        ASSERT_GT(r.w_left_m, 0.0);
        ASSERT_LE(r.w_left_m, 50.0);
        ASSERT_GT(r.w_right_m, 0.0);
        ASSERT_LE(r.w_right_m, 50.0);
        ASSERT_GE(r.h_left_m, 0.0);
        ASSERT_GE(r.coverage_left, 0.0);
        ASSERT_LE(r.coverage_left, 1.0);
        // An open side says so consistently.
        if (r.stations_left == 0) {
            ASSERT_EQ(r.h_left_source, "none");
            ASSERT_EQ(r.w_left_m, 50.0);
        }
        if (r.coverage_left >= 0.5 && r.coverage_right >= 0.5) ++both;
        ++sources[r.h_left_source];
        ++sources[r.h_right_source];
    }
    std::printf(
        "[%s] %zu arcs, %.1f km, %zu buildings, both sides covered: %zu (%.1f%%), stations %ld (%ld "
        "inside)\n",
        label, rows.size(), s.arc_length_km, s.buildings, both,
        100.0 * static_cast<double>(both) / static_cast<double>(rows.size()), s.cast.stations,
        s.cast.stations_inside);
    std::printf("[%s] side height sources:", label);
    for (const auto &kv : sources) std::printf(" %s=%ld", kv.first.c_str(), kv.second);
    std::printf("\n");
    EXPECT_EQ(both, s.arcs_both_sides_covered);
    // A dense centre: a real share of arcs is enclosed on both sides, and not all.
    EXPECT_GT(static_cast<double>(both) / static_cast<double>(rows.size()), 0.15);
    EXPECT_LT(static_cast<double>(both) / static_cast<double>(rows.size()), 0.9);
}

}  // namespace

TEST(ExtractRealData, HelsinkiOsmEndToEnd) {
    const std::string pbf = data_dir() + "/osm/helsinki-center-2019.osm.pbf";
    if (!exists(pbf)) GTEST_SKIP() << "real data absent: " << pbf << " (set UT_DATA_DIR)";
    TempDir dir;
    ux::ExtractOptions opt;
    opt.layers.osm_path = pbf;
    opt.output_path = dir.file("hel.gpkg");
    const ux::Summary s = ux::run_extraction(opt);
    EXPECT_EQ(s.metric_epsg, 32635);
    EXPECT_GT(s.arcs, 800u);
    EXPECT_GT(s.buildings, 400u);
    // Helsinki has heights for about a third of its buildings, some from building:parts.
    EXPECT_GT(s.building_height_sources.at("levels"), 50);
    EXPECT_GT(s.building_height_sources.at("parts"), 10);
    EXPECT_GT(s.building_height_sources.at("measured"), 5);
    check_map(opt.output_path, s, "helsinki");
}

TEST(ExtractRealData, BerlinMvtTilesEndToEnd) {
    const std::string tiles = data_dir() + "/osm/berlin-potsdamer-2021-tiles/14";
    if (!exists(tiles)) GTEST_SKIP() << "real data absent: " << tiles << " (set UT_DATA_DIR)";
    TempDir dir;
    ux::ExtractOptions opt;
    opt.layers.roads_path = tiles;
    opt.layers.buildings_path = tiles;
    opt.output_path = dir.file("berlin.gpkg");
    const ux::Summary s = ux::run_extraction(opt);
    EXPECT_EQ(s.metric_epsg, 32633);
    EXPECT_GT(s.pieces_merged, 0);  // buildings cut at tile edges were joined
    EXPECT_GT(s.building_height_sources.at("measured"), 1000);
    check_map(opt.output_path, s, "berlin-mvt");
}

TEST(ExtractRealData, MonacoOsmEndToEnd) {
    const std::string pbf = data_dir() + "/osm/monaco-2016.osm.pbf";
    if (!exists(pbf)) GTEST_SKIP() << "real data absent: " << pbf << " (set UT_DATA_DIR)";
    TempDir dir;
    ux::ExtractOptions opt;
    opt.layers.osm_path = pbf;
    opt.output_path = dir.file("monaco.gpkg");
    const ux::Summary s = ux::run_extraction(opt);
    EXPECT_EQ(s.metric_epsg, 32632);
    EXPECT_GT(s.buildings, 20000u);
    EXPECT_GT(s.arcs, 1500u);
    check_map(opt.output_path, s, "monaco");
}
