// Hostile and odd inputs: a vertex off the Earth, a damaged file, a facade whose bottom
// is above its top, repeated feature ids, the same features in another order. Each
// ends with the answer of a clean input (hand-worked) and a count of what was dropped,
// or with a message that names the problem.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <map>

#include "urbantrench/extract/extract.hpp"
#include "scene.hpp"
#include "common/data_dir.hpp"

using namespace ut_test;
namespace ux = ut::extract;

namespace {

constexpr double kTolWidthM = 1e-6;  // the lon/lat round trip costs nanometres
constexpr double kTolHeightM = 1e-9;

using ut_test::data_dir;

// Local UTM 33N coordinates of the scenes (scene.hpp) to lon/lat, through OGR.
void local_to_lonlat(const P &p, double &lon_deg, double &lat_deg) {
    OGRSpatialReference utm, wgs84;
    utm.importFromEPSG(32633);
    wgs84.importFromEPSG(4326);
    utm.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    wgs84.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    std::unique_ptr<OGRCoordinateTransformation> ct(OGRCreateCoordinateTransformation(&utm, &wgs84));
    double x = kOriginX + p.x, y = kOriginY + p.y;
    if (!ct || !ct->Transform(1, &x, &y)) throw std::runtime_error("test cannot convert to lon/lat");
    lon_deg = x;
    lat_deg = y;
}

// A vertex given either in local metres or as raw lon/lat (for the odd ones).
struct Vertex {
    P local;
    bool raw = false;
    double lon_deg = 0, lat_deg = 0;
};

Vertex at(double x, double y) {
    return Vertex{{x, y}, false, 0, 0};
}
Vertex raw(double lon_deg, double lat_deg) {
    return Vertex{{0, 0}, true, lon_deg, lat_deg};
}

// Roads in EPSG:4326 (fields highway, name, osm_id).
void write_lonlat_roads(const std::string &path, const std::vector<std::vector<Vertex>> &lines) {
    GDALDataset *ds = create_vector(path, "GPKG");
    ASSERT_NE(ds, nullptr);
    OGRSpatialReference srs;
    srs.importFromEPSG(4326);
    srs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    OGRLayer *l = ds->CreateLayer("roads", &srs, wkbLineString, nullptr);
    OGRFieldDefn hw("highway", OFTString), id("osm_id", OFTInteger64);
    l->CreateField(&hw);
    l->CreateField(&id);
    long long next_id = 1;
    for (const auto &line : lines) {
        OGRFeature f(l->GetLayerDefn());
        f.SetField("highway", "residential");
        f.SetField("osm_id", static_cast<GIntBig>(next_id++));
        OGRLineString ls;
        for (const Vertex &v : line) {
            double lon = v.lon_deg, lat = v.lat_deg;
            if (!v.raw) local_to_lonlat(v.local, lon, lat);
            ls.addPoint(lon, lat);
        }
        f.SetGeometry(&ls);
        ASSERT_EQ(l->CreateFeature(&f), OGRERR_NONE);
    }
    GDALClose(ds);
}

// Buildings in EPSG:4326, so that a vertex can be put anywhere.
void write_lonlat_buildings(const std::string &path, const std::vector<std::pair<std::vector<Vertex>, std::string>> &bs) {
    GDALDataset *ds = create_vector(path, "GPKG");
    ASSERT_NE(ds, nullptr);
    OGRSpatialReference srs;
    srs.importFromEPSG(4326);
    srs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    OGRLayer *l = ds->CreateLayer("buildings", &srs, wkbPolygon, nullptr);
    OGRFieldDefn h("height", OFTString);
    l->CreateField(&h);
    for (const auto &b : bs) {
        OGRFeature f(l->GetLayerDefn());
        f.SetField("height", b.second.c_str());
        OGRPolygon poly;
        auto *ring = new OGRLinearRing();
        for (const Vertex &v : b.first) {
            double lon = v.lon_deg, lat = v.lat_deg;
            if (!v.raw) local_to_lonlat(v.local, lon, lat);
            ring->addPoint(lon, lat);
        }
        ring->closeRings();
        poly.addRingDirectly(ring);
        f.SetGeometry(&poly);
        ASSERT_EQ(l->CreateFeature(&f), OGRERR_NONE);
    }
    GDALClose(ds);
}

std::vector<Vertex> box_lonlat(double x0, double y0, double x1, double y1) {
    return {at(x0, y0), at(x1, y0), at(x1, y1), at(x0, y1)};
}

// The straight street of the scenes (left facade 8 m away and 21 m high, right 11 m
// and 15 m), in lon/lat.
std::vector<std::pair<std::vector<Vertex>, std::string>> straight_street_buildings() {
    return {{box_lonlat(-20, 8, 120, 30), "21"}, {box_lonlat(-20, -40, 120, -11), "15"}};
}

long warning(const ux::Summary &s, const std::string &part) {
    long n = 0;
    for (const auto &kv : s.warnings)
        if (kv.first.find(part) != std::string::npos) n += kv.second;
    return n;
}

struct Outcome {
    ux::Summary summary;
    std::vector<ArcRow> rows;
};

Outcome run(const TempDir &dir, ux::ExtractOptions opt = {}) {
    opt.layers.roads_path = dir.file("roads.gpkg");
    opt.layers.buildings_path = dir.file("buildings.gpkg");
    opt.output_path = dir.file("map.gpkg");
    opt.cast.threads = 1;
    Outcome r;
    r.summary = ux::run_extraction(opt);
    r.rows = read_arcs(opt.output_path);
    return r;
}

void expect_straight_street(const Outcome &r) {
    EXPECT_EQ(r.summary.metric_epsg, 32633);
    ASSERT_EQ(r.rows.size(), 1u);
    EXPECT_NEAR(r.rows[0].length_m, 100.0, kTolWidthM);
    EXPECT_NEAR(r.rows[0].w_left_m, 8.0, kTolWidthM);
    EXPECT_NEAR(r.rows[0].w_right_m, 11.0, kTolWidthM);
    EXPECT_NEAR(r.rows[0].h_left_m, 21.0, kTolHeightM);
    EXPECT_NEAR(r.rows[0].h_right_m, 15.0, kTolHeightM);
}

}  // namespace

// A stray vertex past the antimeridian (lon -222) once moved the map to UTM zone 14
// with 10 % errors; it is counted, dropped, and the street comes out as drawn.
TEST(ExtentSanity, VertexOffTheEarthIsDroppedAndDoesNotMoveTheZone) {
    TempDir dir;
    write_lonlat_roads(dir.file("roads.gpkg"), {{at(0, 0), at(50, 0), raw(-222.0, 52.3), at(100, 0)}});
    write_lonlat_buildings(dir.file("buildings.gpkg"), straight_street_buildings());
    const Outcome r = run(dir);
    expect_straight_street(r);
    EXPECT_EQ(warning(r.summary, "road: vertex off the Earth (dropped)"), 1);
}

TEST(ExtentSanity, VertexFarFromTheBulkIsDroppedAndDoesNotMoveTheZone) {
    TempDir dir;
    // On the Earth, but 7,000 km away (Kansas): a typo, not a street of this map.
    write_lonlat_roads(dir.file("roads.gpkg"), {{at(0, 0), at(50, 0), raw(-99.0, 38.5), at(100, 0)}});
    write_lonlat_buildings(dir.file("buildings.gpkg"), straight_street_buildings());
    const Outcome r = run(dir);
    expect_straight_street(r);
    EXPECT_EQ(warning(r.summary, "km from the bulk of the roads (dropped)"), 1);
}

TEST(ExtentSanity, LatitudePastThePoleIsOffTheEarth) {
    TempDir dir;
    write_lonlat_roads(dir.file("roads.gpkg"), {{at(0, 0), raw(15.0, 95.0), at(50, 0), at(100, 0)}});
    write_lonlat_buildings(dir.file("buildings.gpkg"), straight_street_buildings());
    const Outcome r = run(dir);
    expect_straight_street(r);
    EXPECT_EQ(warning(r.summary, "road: vertex off the Earth (dropped)"), 1);
}

TEST(ExtentSanity, BuildingWithAVertexOffTheEarthIsSkippedAndCounted) {
    TempDir dir;
    write_lonlat_roads(dir.file("roads.gpkg"), {{at(0, 0), at(100, 0)}});
    auto bs = straight_street_buildings();
    // A third building across the street's left side, 4 m away, with one wild vertex:
    // were it kept, the left facade would be 4 m away, not 8 m.
    bs.push_back({{at(-20, 4), at(120, 4), raw(400.0, 52.3), at(-20, 6)}, "30"});
    write_lonlat_buildings(dir.file("buildings.gpkg"), bs);
    const Outcome r = run(dir);
    expect_straight_street(r);
    EXPECT_EQ(warning(r.summary, "building: vertex off the Earth (skipped)"), 1);
}

TEST(ExtentSanity, MetricCoordinatesLabelledAsLonLatAreRefusedWithTheCrsNamed) {
    TempDir dir;
    write_roads(dir.file("roads.gpkg"), {SceneRoad{{{0, 0}, {100, 0}}}}, "GPKG", 4326);
    write_buildings(dir.file("buildings.gpkg"), {box(-20, 8, 120, 30, "21")});
    try {
        run(dir);
        FAIL() << "no error";
    } catch (const ux::Error &e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("do not lie on the Earth"), std::string::npos) << msg;
        EXPECT_NE(msg.find("EPSG:4326"), std::string::npos) << msg;
    }
}

// A truncated PBF once gave "no road lines of the wanted classes".
TEST(DamagedInput, TruncatedPbfIsNamedDamagedWithGdalsWords) {
    const std::string pbf = data_dir() + "/osm/helsinki-center-2019.osm.pbf";
    if (!exists(pbf)) GTEST_SKIP() << "real data absent: " << pbf << " (set UT_DATA_DIR)";
    TempDir dir;
    const std::string bytes = file_bytes(pbf);
    const std::string cut = dir.file("cut.osm.pbf");
    std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() * 4 / 10);
    std::string log;
    EXPECT_EQ(run_cli("--osm '" + cut + "' -o '" + dir.file("map.gpkg") + "'", &log), 1) << log;
    EXPECT_NE(log.find("osm input '" + cut + "' is damaged"), std::string::npos) << log;
    EXPECT_NE(log.find("GDAL: "), std::string::npos) << log;
    EXPECT_FALSE(exists(dir.file("map.gpkg")));
}

TEST(DamagedInput, CorruptPbfBlockIsNamedDamaged) {
    const std::string pbf = data_dir() + "/osm/helsinki-center-2019.osm.pbf";
    if (!exists(pbf)) GTEST_SKIP() << "real data absent: " << pbf << " (set UT_DATA_DIR)";
    TempDir dir;
    std::string bytes = file_bytes(pbf);
    ASSERT_GT(bytes.size(), 400000u);
    // Every 250th byte of 50 kB in the middle inverted: the file keeps its length.
    for (size_t i = 300000; i < 350000; i += 250) bytes[i] = static_cast<char>(~bytes[i]);
    const std::string bad = dir.file("bad.osm.pbf");
    std::ofstream(bad, std::ios::binary) << bytes;
    std::string log;
    EXPECT_EQ(run_cli("--osm '" + bad + "' -o '" + dir.file("map.gpkg") + "'", &log), 1) << log;
    EXPECT_NE(log.find("is damaged (GDAL: "), std::string::npos) << log;
    EXPECT_FALSE(exists(dir.file("map.gpkg")));
}

// A truncated tile once gave a partial map and exit 0.
TEST(DamagedInput, TruncatedMvtTileIsNamedDamaged) {
    const std::string tiles = data_dir() + "/osm/berlin-potsdamer-2021-tiles/14";
    if (!exists(tiles)) GTEST_SKIP() << "real data absent: " << tiles << " (set UT_DATA_DIR)";
    TempDir dir;
    // The MVT driver wants the zoom level as the folder name.
    const std::string copy = dir.file("14");
    for (const char *tile : {"8800/5373.pbf", "8800/5374.pbf", "8801/5373.pbf", "8801/5374.pbf"}) {
        const std::string from = tiles + "/" + tile, to = copy + "/" + tile;
        ASSERT_EQ(std::system(("mkdir -p \"$(dirname '" + to + "')\"").c_str()), 0);
        std::string bytes = file_bytes(from);
        ASSERT_FALSE(bytes.empty()) << from;
        if (std::string(tile) == "8800/5373.pbf") bytes.resize(bytes.size() / 10);
        std::ofstream(to, std::ios::binary) << bytes;
    }
    std::string log;
    EXPECT_EQ(run_cli("--roads '" + copy + "' --buildings '" + copy + "' -o '" + dir.file("map.gpkg") + "'", &log),
              1)
        << log;
    EXPECT_NE(log.find("is damaged"), std::string::npos) << log;
    EXPECT_FALSE(exists(dir.file("map.gpkg")));
}

namespace {

// Buildings with a min_height field (text, as OSM-derived layers have it).
void write_buildings_with_min_height(const std::string &path,
                                     const std::vector<std::tuple<SceneBuilding, std::string>> &bs) {
    GDALDataset *ds = create_vector(path, "GPKG");
    ASSERT_NE(ds, nullptr);
    OGRSpatialReference srs;
    srs.importFromEPSG(32633);
    OGRLayer *l = ds->CreateLayer("buildings", &srs, wkbPolygon, nullptr);
    OGRFieldDefn h("height", OFTString), mh("min_height", OFTString);
    l->CreateField(&h);
    l->CreateField(&mh);
    for (const auto &entry : bs) {
        const SceneBuilding &b = std::get<0>(entry);
        OGRFeature f(l->GetLayerDefn());
        f.SetField("height", b.height.c_str());
        if (!std::get<1>(entry).empty()) f.SetField("min_height", std::get<1>(entry).c_str());
        OGRPolygon poly;
        auto *ring = new OGRLinearRing();
        for (const P &p : b.ring) ring->addPoint(kOriginX + p.x, kOriginY + p.y);
        ring->closeRings();
        poly.addRingDirectly(ring);
        f.SetGeometry(&poly);
        ASSERT_EQ(l->CreateFeature(&f), OGRERR_NONE);
    }
    GDALClose(ds);
}

}  // namespace

TEST(DroppedFeatures, MinHeightAboveHeightIsCounted) {
    TempDir dir;
    write_roads(dir.file("roads.gpkg"), {SceneRoad{{{0, 0}, {100, 0}}}});
    write_buildings_with_min_height(dir.file("buildings.gpkg"),
                                    {{box(-20, 8, 120, 30, "21"), ""},
                                     {box(-20, 4, 120, 6, "10"), "12"},  // bottom above top: no facade
                                     {box(-20, -40, 120, -11, "15"), "0"}});
    const Outcome r = run(dir);
    ASSERT_EQ(r.rows.size(), 1u);
    EXPECT_NEAR(r.rows[0].w_left_m, 8.0, kTolWidthM);
    EXPECT_NEAR(r.rows[0].w_right_m, 11.0, kTolWidthM);  // min_height 0 is a valid bottom
    EXPECT_EQ(warning(r.summary, "building: min_height at or above its height"), 1);
    EXPECT_EQ(warning(r.summary, "unparsable"), 0);
    EXPECT_EQ(r.summary.buildings, 2u);
}

TEST(DroppedFeatures, UnparsableMinHeightIsCounted) {
    TempDir dir;
    write_roads(dir.file("roads.gpkg"), {SceneRoad{{{0, 0}, {100, 0}}}});
    write_buildings_with_min_height(dir.file("buildings.gpkg"),
                                    {{box(-20, 8, 120, 30, "21"), "ground"}, {box(-20, -40, 120, -11, "15"), ""}});
    const Outcome r = run(dir);
    EXPECT_EQ(warning(r.summary, "building: unparsable min_height"), 1);
    ASSERT_EQ(r.rows.size(), 1u);
    EXPECT_NEAR(r.rows[0].w_left_m, 8.0, kTolWidthM);  // the facade stands on the ground
}

namespace {

std::map<long long, std::string> ids_to_rows(const std::vector<ArcRow> &rows) {
    std::map<long long, std::string> out;
    for (const ArcRow &r : rows) out[r.arc_id] = r.all_fields;
    return out;
}

Outcome run_scene(const std::vector<SceneRoad> &roads) {
    TempDir dir;
    write_roads(dir.file("roads.gpkg"), roads);
    write_buildings(dir.file("buildings.gpkg"), {box(-20, 8, 120, 30, "21"), box(-20, -40, 120, -11, "15")});
    return run(dir);
}

}  // namespace

// Two features sharing one id (as tiles and some exports have it) in either order.
TEST(StableArcIds, SameFeaturesInAnotherOrderGiveTheSameIds) {
    const SceneRoad a{{{0, 0}, {100, 0}}, "residential", "A", 7};
    const SceneRoad b{{{0, 50}, {100, 50}}, "residential", "B", 7};
    const SceneRoad c{{{0, -60}, {100, -60}}, "residential", "C", 3};
    const Outcome ab = run_scene({a, b, c}), ba = run_scene({c, b, a});
    ASSERT_EQ(ab.rows.size(), 3u);
    EXPECT_EQ(ids_to_rows(ab.rows), ids_to_rows(ba.rows));
}

TEST(StableArcIds, AnotherStreetDoesNotRenumberTheOthers) {
    const SceneRoad a{{{0, 0}, {100, 0}}, "residential", "A", 7};
    const SceneRoad far{{{0, 500}, {100, 500}}, "residential", "Far", 1};
    const Outcome alone = run_scene({a}), with = run_scene({far, a});
    ASSERT_EQ(alone.rows.size(), 1u);
    ASSERT_EQ(with.rows.size(), 2u);
    long long id_with = 0;
    for (const ArcRow &r : with.rows)
        if (r.name == "A") id_with = r.arc_id;
    EXPECT_EQ(alone.rows[0].arc_id, id_with);
}

// An exact repeat once made every vertex look shared: two identical arcs, two ids.
TEST(StableArcIds, RepeatedFeatureIsOneArcAndCounted) {
    const SceneRoad a{{{0, 0}, {50, 0}, {100, 0}}, "residential", "A", 7};
    const Outcome r = run_scene({a, a});
    ASSERT_EQ(r.rows.size(), 1u);
    EXPECT_NEAR(r.rows[0].length_m, 100.0, kTolWidthM);
    EXPECT_EQ(warning(r.summary, "road: repeat of a feature with the same id and line (skipped)"), 1);
}
