// Reading layers: height parsing, OSM tags, tile-piece merging, the metric frame, SHA-256.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include <gdal_utils.h>

#include "osm_tags.hpp"
#include "urbantrench/extract/extract.hpp"
#include "scene.hpp"

using namespace ut_test;
namespace ux = ut::extract;

TEST(ParseHeight, AcceptsTheUsualSpellings) {
    double h = 0;
    EXPECT_TRUE(ux::parse_height_m("12", h));
    EXPECT_DOUBLE_EQ(h, 12.0);
    EXPECT_TRUE(ux::parse_height_m("12.5 m", h));
    EXPECT_DOUBLE_EQ(h, 12.5);
    EXPECT_TRUE(ux::parse_height_m("12,5", h));
    EXPECT_DOUBLE_EQ(h, 12.5);
    EXPECT_TRUE(ux::parse_height_m(" 7m ", h));
    EXPECT_DOUBLE_EQ(h, 7.0);
    EXPECT_TRUE(ux::parse_height_m("40'", h));
    EXPECT_DOUBLE_EQ(h, 40 * 0.3048);
    EXPECT_TRUE(ux::parse_height_m("40 ft", h));
    EXPECT_DOUBLE_EQ(h, 40 * 0.3048);
    EXPECT_TRUE(ux::parse_height_m("12'6\"", h));
    EXPECT_DOUBLE_EQ(h, 12 * 0.3048 + 6 * 0.0254);
}

TEST(ParseHeight, RejectsGarbageInsteadOfGuessing) {
    double h = -1;
    for (const char *bad :
         {"", "tall", "m", "-3", "0", "12;15", "12 floors", "1e9", "5000", "12.5.3", "nan"}) {
        EXPECT_FALSE(ux::parse_height_m(bad, h)) << bad;
    }
    EXPECT_EQ(h, -1);
    double l = -1;
    EXPECT_TRUE(ux::parse_levels("5", l));
    EXPECT_EQ(l, 5);
    EXPECT_FALSE(ux::parse_levels("5 floors", l));
    EXPECT_FALSE(ux::parse_levels("-2", l));
}

TEST(OsmTags, ParsesHstoreLikeOtherTags) {
    const ux::OsmTags t("\"building:levels\"=>\"6\",\"height\"=>\"21.5\",\"name:fi\"=>\"Say \\\"hi\\\"\"");
    EXPECT_EQ(t.get("building:levels"), "6");
    EXPECT_EQ(t.get("height"), "21.5");
    EXPECT_EQ(t.get("name:fi"), "Say \"hi\"");
    EXPECT_FALSE(t.has("building:part"));
    EXPECT_EQ(t.get("missing"), "");
    const ux::OsmTags empty("");
    EXPECT_FALSE(empty.has("height"));
}

// Both CLIs take PATH[:LAYER]; an existing path wins even when it holds a ':'.
TEST(PathLayer, SplitsOnTheLastColonUnlessThePathExists) {
    std::string path, layer;
    ut::extract::split_path_layer("/no/such/dir/tiles:building", path, layer);
    EXPECT_EQ(path, "/no/such/dir/tiles");
    EXPECT_EQ(layer, "building");
    ut::extract::split_path_layer("/no/such/roads.gpkg", path, layer);
    EXPECT_EQ(path, "/no/such/roads.gpkg");
    EXPECT_EQ(layer, "");
    const std::string odd = ::testing::TempDir() + "ut_odd:name.geojson";
    std::FILE *f = std::fopen(odd.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fclose(f);
    ut::extract::split_path_layer(odd, path, layer);
    EXPECT_EQ(path, odd);
    EXPECT_EQ(layer, "");
    std::remove(odd.c_str());
    ut::extract::split_path_layer("trailing:", path, layer);
    EXPECT_EQ(path, "trailing:");
    EXPECT_EQ(layer, "");
}

TEST(Sha256, KnownVectors) {
    EXPECT_EQ(ux::sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
    EXPECT_EQ(ux::sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
    EXPECT_EQ(ux::sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
              "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

TEST(MetricFrame, UtmZoneAndRoundTrip) {
    const ux::MetricFrame f = ux::MetricFrame::utm_for(24.94, 60.17);  // Helsinki
    EXPECT_EQ(f.epsg(), 32635);
    EXPECT_NE(f.wkt().find("UTM zone 35N"), std::string::npos);
    EXPECT_EQ(ux::MetricFrame::utm_for(7.42, 43.73).epsg(), 32632);   // Monaco
    EXPECT_EQ(ux::MetricFrame::utm_for(-58.4, -34.6).epsg(), 32721);  // Buenos Aires
    // The central meridian of zone 33 maps to the false easting.
    const ux::MetricFrame z33 = ux::MetricFrame::from_epsg(32633);
    const ux::XY p = z33.from_lonlat(15.0, 52.0);
    EXPECT_NEAR(p.x_m, 500000.0, 1e-6);
    double lon = 0, lat = 0;
    z33.to_lonlat(ux::XY{p.x_m + 1000.0, p.y_m + 2000.0}, lon, lat);
    const ux::XY back = z33.from_lonlat(lon, lat);
    EXPECT_NEAR(back.x_m, p.x_m + 1000.0, 1e-6);
    EXPECT_NEAR(back.y_m, p.y_m + 2000.0, 1e-6);
    EXPECT_EQ(ux::MetricFrame().epsg(), 0);
    EXPECT_THROW(ux::MetricFrame().from_lonlat(15.0, 52.0), ux::Error);
}

namespace {

// Two pieces of one 60 x 30 m building cut at x = 30 with a 0.4 m seam (as tile
// quantisation leaves it), and a road running along the seam, through the building.
void write_split_building(const std::string &roads, const std::string &buildings, double gap_m) {
    write_roads(roads, {SceneRoad{{{30, -40}, {30, 60}}}});
    write_buildings(buildings, {box(0, 0, 30 - gap_m / 2, 30, "20"), box(30 + gap_m / 2, 0, 60, 30, "20"),
                                box(100, 0, 130, 30, "20"),
                                box(130.3, 0, 160, 30, "35")});  // touching, different heights
}

}  // namespace

TEST(TilePieces, MergedIntoOneFootprintWithoutTheSeam) {
    TempDir dir;
    write_split_building(dir.file("r.gpkg"), dir.file("b.gpkg"), 0.4);
    ux::LayerOptions opt;
    opt.roads_path = dir.file("r.gpkg");
    opt.buildings_path = dir.file("b.gpkg");
    opt.merge_pieces = ux::LayerOptions::Merge::always;
    const ux::LayerData data = ux::read_layers(opt);
    ASSERT_EQ(data.buildings.size(), 3u);  // the pair merged; different heights stay apart
    EXPECT_EQ(data.pieces_merged, 1);
    const ux::Building *merged = nullptr;
    for (const auto &b : data.buildings)
        if (b.pieces == 2) merged = &b;
    ASSERT_NE(merged, nullptr);
    // No vertex of the merged outline lies inside the building's interior (the seam is gone).
    for (const ux::XY &p : merged->outer) {
        const double x = p.x_m - kOriginX, y = p.y_m - kOriginY;
        const bool interior = x > 0.5 && x < 59.5 && y > 0.5 && y < 29.5;
        EXPECT_FALSE(interior) << x << "," << y;
    }
    double xmin = 1e18, xmax = -1e18;
    for (const ux::XY &p : merged->outer) {
        xmin = std::min(xmin, p.x_m - kOriginX);
        xmax = std::max(xmax, p.x_m - kOriginX);
    }
    EXPECT_NEAR(xmin, 0.0, 0.05);
    EXPECT_NEAR(xmax, 60.0, 0.05);
}

TEST(TilePieces, SeamDoesNotBecomeAFacade) {
    // Cast along the seam: merged, the stations over the building are "inside" and no
    // cast reports the 0.2 m seam walls; unmerged, they would (the check can fail).
    TempDir dir;
    write_split_building(dir.file("r.gpkg"), dir.file("b.gpkg"), 0.4);
    for (auto mode : {ux::LayerOptions::Merge::always, ux::LayerOptions::Merge::never}) {
        ux::LayerOptions opt;
        opt.roads_path = dir.file("r.gpkg");
        opt.buildings_path = dir.file("b.gpkg");
        opt.merge_pieces = mode;
        const ux::LayerData data = ux::read_layers(opt);
        const auto arcs = ux::split_roads(data.roads);
        ASSERT_EQ(arcs.size(), 1u);
        const auto prof = ux::cast_arcs(arcs, data.buildings, ux::CastOptions{});
        ASSERT_EQ(prof.size(), 1u);
        if (mode == ux::LayerOptions::Merge::always) {
            EXPECT_EQ(prof[0].stations_inside, 6);  // y = 2.5 .. 27.5
            EXPECT_EQ(prof[0].left.hits, 0);
            EXPECT_EQ(prof[0].right.hits, 0);
        } else {
            EXPECT_EQ(prof[0].stations_inside, 0);
            EXPECT_EQ(prof[0].left.hits, 6);
            EXPECT_NEAR(prof[0].left.width_m, 0.2, 1e-6);
        }
    }
}

TEST(TilePieces, RealMvtTilesFromGdalAreMergedAutomatically) {
    // GDAL's own MVT writer clips a building that straddles a zoom-14 tile edge
    // (x = 1487158.82 m in EPSG:3857) into two pieces; reading the tile folder merges them.
    TempDir dir;
    const std::string src = dir.file("in.geojson");
    {
        std::ofstream f(src);
        f << R"({"type":"FeatureCollection","crs":{"type":"name","properties":{"name":"EPSG:3857"}},"features":[)"
          << R"({"type":"Feature","properties":{"render_height":20.0,"class":"primary"},"geometry":{"type":"Polygon",)"
          << R"("coordinates":[[[1487130,6894000],[1487190,6894000],[1487190,6894030],[1487130,6894030],[1487130,6894000]]]}},)"
          << R"({"type":"Feature","properties":{"class":"primary"},"geometry":{"type":"LineString",)"
          << R"("coordinates":[[1487100,6893980],[1487220,6893980]]}}]})";
    }
    GDALAllRegister();
    GDALDatasetH in = GDALOpenEx(src.c_str(), GDAL_OF_VECTOR, nullptr, nullptr, nullptr);
    ASSERT_NE(in, nullptr);
    const char *args[] = {"-f",         "MVT",   "-dsco",    "MINZOOM=14", "-dsco",
                          "MAXZOOM=14", "-dsco", "BUFFER=0", nullptr};
    GDALVectorTranslateOptions *o = GDALVectorTranslateOptionsNew(const_cast<char **>(args), nullptr);
    const std::string tiles = dir.file("tiles");
    GDALDatasetH outds = GDALVectorTranslate(tiles.c_str(), nullptr, 1, &in, o, nullptr);
    GDALVectorTranslateOptionsFree(o);
    ASSERT_NE(outds, nullptr);
    GDALClose(outds);
    GDALClose(in);

    ux::LayerOptions opt;
    opt.roads_path = tiles + "/14";
    opt.roads_layer = "in";
    opt.buildings_path = tiles + "/14";
    opt.buildings_layer = "in";
    opt.merge_pieces = ux::LayerOptions::Merge::never;
    ux::LayerData data;
    // GDAL wrote one layer holding both the polygon and the line; lines are not buildings.
    data = ux::read_layers(opt);
    EXPECT_EQ(data.buildings_driver, "MVT");
    ASSERT_EQ(data.buildings.size(), 2u) << "GDAL did not clip the building at the tile edge";
    opt.merge_pieces = ux::LayerOptions::Merge::automatic;
    data = ux::read_layers(opt);
    ASSERT_EQ(data.buildings.size(), 1u);
    EXPECT_EQ(data.buildings[0].pieces, 2);
    EXPECT_EQ(data.buildings[0].height_source, ux::HeightSource::measured);
    EXPECT_DOUBLE_EQ(data.buildings[0].height_m, 20.0);
}
