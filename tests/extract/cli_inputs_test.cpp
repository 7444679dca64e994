// utrench-extract on broken inputs: a clear message, a non-zero exit when nothing
// sensible can be written, counted warnings otherwise; never a partial or overwritten map.
#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>

#include <nlohmann/json.hpp>

#include "scene.hpp"

using namespace ut_test;

namespace {

class ExtractCli : public ::testing::Test {
  protected:
    TempDir dir;
    std::string roads, buildings, out, good_bytes;

    // One good map for the whole suite: each test starts from a copy of it.
    static std::string &good_map() {
        static std::string bytes;
        return bytes;
    }

    static void SetUpTestSuite() {
        TempDir d;
        write_roads(d.file("roads.gpkg"), {SceneRoad{{{0, 0}, {100, 0}}}});
        write_buildings(d.file("buildings.gpkg"),
                        {box(-20, 8, 120, 30, "21"), box(-20, -40, 120, -11, "15")});
        std::string log;
        if (run_cli("--roads '" + d.file("roads.gpkg") + "' --buildings '" + d.file("buildings.gpkg") +
                        "' -o '" + d.file("map.gpkg") + "'",
                    &log) == 0)
            good_map() = file_bytes(d.file("map.gpkg"));
        else
            std::fprintf(stderr, "good run failed: %s\n", log.c_str());
    }

    void SetUp() override {
        roads = dir.file("roads.gpkg");
        buildings = dir.file("buildings.gpkg");
        out = dir.file("map.gpkg");
        write_roads(roads, {SceneRoad{{{0, 0}, {100, 0}}}});
        write_buildings(buildings, {box(-20, 8, 120, 30, "21"), box(-20, -40, 120, -11, "15")});
        good_bytes = good_map();
        ASSERT_FALSE(good_bytes.empty()) << "the suite's good run failed";
        std::ofstream(out, std::ios::binary) << good_bytes;
    }

    // A fatal run: non-zero exit, the message names the problem, the good map is
    // untouched and no temp file is left beside it.
    void expect_fatal(const std::string &args, const std::string &message_part) {
        std::string log;
        const int rc = run_cli(args + " -o '" + out + "'", &log);
        EXPECT_NE(rc, 0) << log;
        EXPECT_NE(log.find(message_part), std::string::npos) << "message was: " << log;
        EXPECT_EQ(file_bytes(out), good_bytes) << "the existing map was modified";
        for (const std::string &name : dir.list())
            EXPECT_TRUE(name.find(".tmp") == std::string::npos) << "left behind: " << name;
    }
};

}  // namespace

TEST_F(ExtractCli, GoodRunWritesAMapGdalOpens) {
    const auto rows = read_arcs(out);
    ASSERT_EQ(rows.size(), 1u);
    EXPECT_NEAR(rows[0].w_left_m, 8.0, 1e-6);
}

TEST_F(ExtractCli, MissingFile) {
    expect_fatal("--roads '" + dir.file("nope.gpkg") + "' --buildings '" + buildings + "'", "no such file");
}

TEST_F(ExtractCli, MissingLayer) {
    expect_fatal("--roads '" + roads + ":streets' --buildings '" + buildings + "'", "has no layer 'streets'");
}

TEST_F(ExtractCli, MissingField) {
    expect_fatal("--roads '" + roads + "' --buildings '" + buildings + "' --height-field hoehe",
                 "no height field 'hoehe'");
    expect_fatal("--roads '" + roads + "' --buildings '" + buildings + "' --road-class-field typ",
                 "no road class field 'typ'");
}

TEST_F(ExtractCli, UnreadableCrs) {
    // A Shapefile without .prj has no CRS at all.
    const std::string shp = dir.file("nocrs.shp");
    write_roads(shp, {SceneRoad{{{0, 0}, {100, 0}}}}, "ESRI Shapefile", 0);
    ASSERT_TRUE(exists(shp));
    expect_fatal("--roads '" + shp + "' --buildings '" + buildings + "'", "no coordinate reference system");
}

TEST_F(ExtractCli, NotAVectorFile) {
    const std::string junk = dir.file("junk.geojson");
    {
        std::ofstream f(junk);
        f << "this is not geojson {";
    }
    expect_fatal("--roads '" + junk + "' --buildings '" + buildings + "'", "GDAL cannot read it");
}

TEST_F(ExtractCli, RoadLayerWithoutLines) {
    expect_fatal("--roads '" + buildings + "' --buildings '" + buildings + "'", "no line geometries");
}

TEST_F(ExtractCli, BuildingLayerWithoutPolygons) {
    expect_fatal("--roads '" + roads + "' --buildings '" + roads + "'", "no polygon geometries");
}

TEST_F(ExtractCli, NoUsableBuilding) {
    const std::string tiny = dir.file("tiny.gpkg");
    write_buildings(tiny, {SceneBuilding{{{30, 20}, {40, 20}, {30, 20}}, "5", ""}});  // zero area
    expect_fatal("--roads '" + roads + "' --buildings '" + tiny + "'", "no usable building footprints");
}

TEST_F(ExtractCli, NoRoadOfTheWantedClasses) {
    expect_fatal("--roads '" + roads + "' --buildings '" + buildings + "' --road-classes motorway",
                 "no road lines");
}

TEST_F(ExtractCli, OutputFolderMissing) {
    std::string log;
    const int rc = run_cli("--roads '" + roads + "' --buildings '" + buildings + "' -o '" +
                               dir.file("no/such/folder/map.gpkg") + "'",
                           &log);
    EXPECT_NE(rc, 0);
    EXPECT_NE(log.find("cannot write"), std::string::npos) << log;
}

TEST_F(ExtractCli, OutputThatIsAnInputIsRefused) {
    const std::string before = file_bytes(roads);
    std::string log;
    EXPECT_EQ(run_cli("--roads '" + roads + "' --buildings '" + buildings + "' -o '" + roads + "'", &log), 1);
    EXPECT_NE(log.find("is also an input"), std::string::npos) << log;
    EXPECT_EQ(file_bytes(roads), before);
}

TEST_F(ExtractCli, BadCommandLine) {
    std::string log;
    EXPECT_EQ(run_cli("--roads '" + roads + "' --buildings '" + buildings + "'", &log), 2);  // no -o
    EXPECT_NE(log.find("no output"), std::string::npos) << log;
    EXPECT_EQ(run_cli("--osm x.pbf --threads zero -o '" + out + "'", &log), 2);
    EXPECT_EQ(run_cli("--frobnicate -o '" + out + "'", &log), 2);
    EXPECT_EQ(file_bytes(out), good_bytes);
}

TEST_F(ExtractCli, UnparsableHeightIsCountedNotGuessed) {
    write_buildings(buildings, {box(-20, 8, 120, 30, "tall"), box(-20, -40, 120, -11, "15")});
    std::string log;
    ASSERT_EQ(run_cli("--roads '" + roads + "' --buildings '" + buildings + "' -o '" + out + "'", &log), 0)
        << log;
    EXPECT_NE(log.find("1  building: unparsable height"), std::string::npos) << log;
    const auto rows = read_arcs(out);
    ASSERT_EQ(rows.size(), 1u);
    EXPECT_EQ(rows[0].h_left_source, "default");
    EXPECT_NEAR(rows[0].h_left_m, 15.0, 1e-9);  // the median of the known heights: just 15
}

TEST_F(ExtractCli, InvalidGeometryIsCountedInTheSummary) {
    write_buildings(buildings, {SceneBuilding{{{-20, 8}, {120, 8}, {-20, 28}, {120, 28}}, "21", ""},
                                box(-20, -40, 120, -11, "15")});
    std::string log;
    ASSERT_EQ(run_cli("--roads '" + roads + "' --buildings '" + buildings + "' -o '" + out + "'", &log), 0)
        << log;
    EXPECT_NE(log.find("1  building: invalid geometry (repaired)"), std::string::npos) << log;
}

TEST_F(ExtractCli, GeoJsonAndFlatGeobufInputs) {
    const std::string rj = dir.file("roads.geojson"), bf = dir.file("buildings.fgb");
    write_roads(rj, {SceneRoad{{{0, 0}, {100, 0}}}}, "GeoJSON");
    write_buildings(bf, {box(-20, 8, 120, 30, "21"), box(-20, -40, 120, -11, "15")}, "FlatGeobuf");
    std::string log;
    ASSERT_EQ(run_cli("--roads '" + rj + "' --buildings '" + bf + "' -o '" + out + "' -q", &log), 0) << log;
    EXPECT_TRUE(log.empty()) << "quiet run printed: " << log;
    const auto rows = read_arcs(out);
    ASSERT_EQ(rows.size(), 1u);
    EXPECT_NEAR(rows[0].w_right_m, 11.0, 1e-6);
    EXPECT_NEAR(rows[0].h_right_m, 15.0, 1e-9);
}

TEST_F(ExtractCli, MapHasTheRtreeMetadataAndInputs) {
    GDALDataset *ds = static_cast<GDALDataset *>(
        GDALOpenEx(out.c_str(), GDAL_OF_VECTOR | GDAL_OF_READONLY, nullptr, nullptr, nullptr));
    ASSERT_NE(ds, nullptr);
    ASSERT_STREQ(ds->GetDriver()->GetDescription(), "GPKG");
    auto scalar = [&](const std::string &sql) {
        std::string v;
        if (OGRLayer *l = ds->ExecuteSQL(sql.c_str(), nullptr, nullptr)) {
            if (OGRFeature *f = l->GetNextFeature()) {
                v = f->GetFieldAsString(0);
                OGRFeature::DestroyFeature(f);
            }
            ds->ReleaseResultSet(l);
        }
        return v;
    };
    EXPECT_EQ(scalar("SELECT HasSpatialIndex('ut_arcs', 'geom')"), "1");
    EXPECT_EQ(scalar("SELECT count(*) FROM rtree_ut_arcs_geom"), "1");
    EXPECT_EQ(scalar("SELECT srs_id FROM gpkg_geometry_columns WHERE table_name = 'ut_arcs'"), "4326");
    EXPECT_EQ(scalar("SELECT geometry_type_name FROM gpkg_geometry_columns WHERE table_name = 'ut_arcs'"),
              "LINESTRING");
    EXPECT_EQ(scalar("PRAGMA user_version"), "10300");  // GeoPackage 1.3
    EXPECT_EQ(scalar("SELECT value FROM ut_metadata WHERE key = 'layout_version_major'"), "1");
    EXPECT_EQ(scalar("SELECT value FROM ut_metadata WHERE key = 'layout_version_minor'"), "3");  // 1.3: the ridge columns
    EXPECT_EQ(scalar("SELECT value FROM ut_metadata WHERE key = 'metric_crs'"), "EPSG:32633");
    EXPECT_EQ(scalar("SELECT value FROM ut_metadata WHERE key = 'param.station_spacing_m'"), "5");
    EXPECT_FALSE(scalar("SELECT value FROM ut_metadata WHERE key = 'created_utc'").empty());
    EXPECT_FALSE(scalar("SELECT value FROM ut_metadata WHERE key = 'software_version'").empty());
    EXPECT_EQ(scalar("SELECT count(*) FROM ut_inputs"), "2");
    EXPECT_EQ(scalar("SELECT group_concat(role) FROM (SELECT role FROM ut_inputs ORDER BY role)"),
              "buildings,roads");
    EXPECT_EQ(scalar("SELECT length(sha256) FROM ut_inputs LIMIT 1"), "64");
    GDALClose(ds);
}

namespace {

// Buildings with a numeric render_height field, as the OpenMapTiles vector tiles have
// them (float32 values, so 3.66 arrives as 3.6600000858...): left of the road the
// tiles' filler, right 15 m, one more away from the road at 21 m.
void write_render_height_buildings(const std::string &path, const std::string &left_height) {
    auto ring = [](double x0, double y0, double x1, double y1) {
        std::ostringstream s;
        s.precision(12);
        s << "[[[" << kOriginX + x0 << ',' << kOriginY + y0 << "],[" << kOriginX + x1 << ',' << kOriginY + y0
          << "],[" << kOriginX + x1 << ',' << kOriginY + y1 << "],[" << kOriginX + x0 << ',' << kOriginY + y1
          << "],[" << kOriginX + x0 << ',' << kOriginY + y0 << "]]]";
        return s.str();
    };
    std::ofstream f(path);
    f << R"({"type":"FeatureCollection","crs":{"type":"name","properties":{"name":"EPSG:32633"}},"features":[)"
      << R"({"type":"Feature","properties":{"render_height":)" << left_height
      << R"(},"geometry":{"type":"Polygon","coordinates":)" << ring(-20, 8, 120, 30) << "}},"
      << R"({"type":"Feature","properties":{"render_height":15},"geometry":{"type":"Polygon","coordinates":)"
      << ring(-20, -40, 120, -11) << "}},"
      << R"({"type":"Feature","properties":{"render_height":21},"geometry":{"type":"Polygon","coordinates":)"
      << ring(300, 300, 320, 320) << "}}]}";
}

std::string metadata(const std::string &map, const std::string &key) {
    std::string v;
    GDALDataset *ds = static_cast<GDALDataset *>(
        GDALOpenEx(map.c_str(), GDAL_OF_VECTOR | GDAL_OF_READONLY, nullptr, nullptr, nullptr));
    if (!ds) return v;
    const std::string sql = "SELECT value FROM ut_metadata WHERE key = '" + key + "'";
    if (OGRLayer *l = ds->ExecuteSQL(sql.c_str(), nullptr, nullptr)) {
        if (OGRFeature *f = l->GetNextFeature()) {
            v = f->GetFieldAsString(0);
            OGRFeature::DestroyFeature(f);
        }
        ds->ReleaseResultSet(l);
    }
    GDALClose(ds);
    return v;
}

}  // namespace

TEST_F(ExtractCli, FillerHeightOfTheVectorTilesIsUnknownNotMeasured) {
    const std::string b = dir.file("tiles.geojson");
    write_render_height_buildings(b, "3.6600000858306885");
    const std::string base = "--roads '" + roads + "' --buildings '" + b + "' -o '" + out + "'";
    std::string log;
    // Default for a render_height field: 3.66 is the tiles' "no height, no levels".
    ASSERT_EQ(run_cli(base, &log), 0) << log;
    EXPECT_NE(log.find("1  building: height equal to a filler value"), std::string::npos) << log;
    auto rows = read_arcs(out);
    ASSERT_EQ(rows.size(), 1u);
    EXPECT_EQ(rows[0].h_left_source, "default");
    EXPECT_NEAR(rows[0].h_left_m, 18.0, 1e-9);  // the median of the known 15 and 21
    EXPECT_EQ(rows[0].h_right_source, "measured");
    EXPECT_NEAR(rows[0].h_right_m, 15.0, 1e-9);
    EXPECT_EQ(metadata(out, "param.unknown_height_values"), "3.66");
    EXPECT_EQ(metadata(out, "param.filler_heights"), "1");

    // none: every height is a measurement.
    ASSERT_EQ(run_cli(base + " --unknown-height-values none", &log), 0) << log;
    rows = read_arcs(out);
    ASSERT_EQ(rows.size(), 1u);
    EXPECT_EQ(rows[0].h_left_source, "measured");
    EXPECT_NEAR(rows[0].h_left_m, 3.66, 1e-6);
    EXPECT_EQ(metadata(out, "param.unknown_height_values"), "none");

    // A given list replaces the default: 15 is unknown, 3.66 a measurement again.
    ASSERT_EQ(run_cli(base + " --unknown-height-values 15", &log), 0) << log;
    rows = read_arcs(out);
    ASSERT_EQ(rows.size(), 1u);
    EXPECT_EQ(rows[0].h_left_source, "measured");
    EXPECT_EQ(rows[0].h_right_source, "default");
    EXPECT_NEAR(rows[0].h_right_m, 0.5 * (3.6600000858306885 + 21.0), 1e-6);

    // A height that is not a filler (3.7 m) stays measured under the default.
    write_render_height_buildings(b, "3.7");
    ASSERT_EQ(run_cli(base, &log), 0) << log;
    rows = read_arcs(out);
    ASSERT_EQ(rows.size(), 1u);
    EXPECT_EQ(rows[0].h_left_source, "measured");
    EXPECT_EQ(log.find("filler value"), std::string::npos) << log;
}

TEST_F(ExtractCli, FillerListMustBeHeights) {
    for (const char *bad : {"abc", "3.66,", "-1", "0", ""}) {
        std::string log;
        EXPECT_EQ(run_cli("--roads '" + roads + "' --buildings '" + buildings +
                              "' --unknown-height-values '" + std::string(bad) + "' -o '" + out + "'",
                          &log),
                  2)
            << bad;
        EXPECT_NE(log.find("--unknown-height-values needs"), std::string::npos) << bad << ": " << log;
        EXPECT_EQ(file_bytes(out), good_bytes);
    }
}

TEST_F(ExtractCli, QualityReportAgreesWithARecountOfTheMap) {
    // Left: two facades 8 m and 20 m from the road (one median cannot describe that side);
    // right: a building without a height (default); a second road with nothing beside it.
    write_roads(roads, {SceneRoad{{{0, 0}, {100, 0}}}, SceneRoad{{{0, 300}, {100, 300}}}});
    write_buildings(buildings, {box(-20, 8, 50, 30, "21"), box(50, 20, 120, 40, "21"), box(-20, -40, 120, -11, ""),
                                box(500, 500, 520, 520, "9")});
    const std::string report = dir.file("quality.json");
    std::string log;
    ASSERT_EQ(run_cli("--roads '" + roads + "' --buildings '" + buildings + "' -o '" + out + "' --report '" +
                          report + "' -q",
                      &log),
              0)
        << log;
    std::ifstream in(report);
    const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
    ASSERT_FALSE(j.is_discarded()) << "the report is not JSON";
    // The recount, from the map's own columns.
    long open = 0, defaults = 0, disagree = 0, sides = 0;
    GDALDataset *ds = static_cast<GDALDataset *>(
        GDALOpenEx(out.c_str(), GDAL_OF_VECTOR | GDAL_OF_READONLY, nullptr, nullptr, nullptr));
    ASSERT_NE(ds, nullptr);
    OGRLayer *l = ds->GetLayerByName("ut_arcs");
    for (auto &f : *l) {
        for (const char *side : {"left", "right"}) {
            ++sides;
            const std::string s = side;
            if (f->GetFieldAsInteger(("stations_" + s).c_str()) == 0) {
                ++open;
                continue;
            }
            if (std::string(f->GetFieldAsString(("h_" + s + "_source").c_str())) == "default") ++defaults;
            if (f->GetFieldAsDouble(("w_" + s + "_spread_m").c_str()) > 4.0 ||
                f->GetFieldAsDouble(("h_" + s + "_spread_m").c_str()) > 4.0)
                ++disagree;
        }
    }
    GDALClose(ds);
    EXPECT_EQ(sides, 4);
    EXPECT_EQ(open, 2);
    EXPECT_EQ(defaults, 1);
    EXPECT_EQ(disagree, 1);
    EXPECT_EQ(j["sides"]["count"], sides);
    EXPECT_EQ(j["sides"]["open"], open);
    EXPECT_EQ(j["sides"]["default_height"], defaults);
    EXPECT_EQ(j["sides"]["disagreeing"]["count"], disagree);
    EXPECT_EQ(j["sides"]["disagreeing"]["width"], 1);
    EXPECT_EQ(j["arcs"]["count"], 2);
    EXPECT_EQ(j["arcs"]["with_a_default_height_side"], 1);
    EXPECT_EQ(j["buildings"]["height_sources"]["measured"], 3);
    EXPECT_EQ(j["buildings"]["height_sources"]["default"], 1);
    EXPECT_DOUBLE_EQ(j["buildings"]["default_height_m"].get<double>(), 21.0);  // median of 21, 21, 9
    // A report path that cannot be written is refused before any work, the map untouched.
    std::ofstream(out, std::ios::binary) << good_bytes;
    expect_fatal("--roads '" + roads + "' --buildings '" + buildings + "' --report '" + dir.path() + "'",
                 "--report");
}

TEST_F(ExtractCli, HeightMapHasTheFootprintsHeightsAndFacadeCells) {
    // 21 m left (y 8..30), 15 m right (y -40..-11), and a 40 m tower overlapping the left one.
    write_buildings(buildings, {box(-20, 8, 120, 30, "21"), box(-20, -40, 120, -11, "15"), box(40, 12, 60, 26, "40")});
    const std::string tif = dir.file("heights.tif");
    std::string log;
    ASSERT_EQ(run_cli("--roads '" + roads + "' --buildings '" + buildings + "' -o '" + out + "' --height-map '" + tif +
                          "' -q",
                      &log),
              0)
        << log;
    GDALDataset *ds = static_cast<GDALDataset *>(GDALOpen(tif.c_str(), GA_ReadOnly));
    ASSERT_NE(ds, nullptr);
    EXPECT_STREQ(ds->GetDriver()->GetDescription(), "GTiff");
    ASSERT_EQ(ds->GetRasterCount(), 2);
    OGRSpatialReference srs(ds->GetProjectionRef());
    EXPECT_EQ(std::string(srs.GetAuthorityCode(nullptr) ? srs.GetAuthorityCode(nullptr) : ""), "32633");
    double gt[6];
    ASSERT_EQ(ds->GetGeoTransform(gt), CE_None);
    EXPECT_DOUBLE_EQ(gt[1], 1.0);
    // Value of band b at scene point (x, y).
    auto at = [&](int band, double x, double y) {
        const int col = static_cast<int>(std::floor((kOriginX + x - gt[0]) / gt[1]));
        const int row = static_cast<int>(std::floor((kOriginY + y - gt[3]) / gt[5]));
        float v = -1.0f;
        if (ds->GetRasterBand(band)->RasterIO(GF_Read, col, row, 1, 1, &v, 1, 1, GDT_Float32, 0, 0) != CE_None)
            return -2.0f;
        return v;
    };
    EXPECT_FLOAT_EQ(at(1, 10.5, 20.5), 21.0f);
    EXPECT_FLOAT_EQ(at(1, 50.5, 20.5), 40.0f);  // the taller where they overlap
    EXPECT_FLOAT_EQ(at(1, 10.5, -20.5), 15.0f);
    EXPECT_FLOAT_EQ(at(1, 10.5, 0.5), 0.0f);   // the street
    // The facades at y = 8 and y = -11 lie on cell edges: a cell on one side of each is marked.
    EXPECT_TRUE(at(2, 10.5, 8.2) == 1.0f || at(2, 10.5, 7.8) == 1.0f);
    EXPECT_TRUE(at(2, 10.5, -11.2) == 1.0f || at(2, 10.5, -10.8) == 1.0f);
    EXPECT_FLOAT_EQ(at(2, 10.5, 20.5), 0.0f);  // inside, not a facade
    EXPECT_FLOAT_EQ(at(2, 10.5, 3.5), 0.0f);   // the street
    GDALClose(ds);
    // A folder as the raster's path is refused before any work, the map untouched.
    std::ofstream(out, std::ios::binary) << good_bytes;
    expect_fatal("--roads '" + roads + "' --buildings '" + buildings + "' --height-map '" + dir.path() + "'",
                 "--height-map");
}

namespace {

// A copy of band 1 of src as a one-band Float32 GeoTIFF, each cell mapped by f(col, row, v).
template <class F>
void derive_raster(const std::string &src, const std::string &dst, F f) {
    GDALDataset *in = static_cast<GDALDataset *>(GDALOpen(src.c_str(), GA_ReadOnly));
    ASSERT_NE(in, nullptr);
    const int nx = in->GetRasterXSize(), ny = in->GetRasterYSize();
    std::vector<float> v(static_cast<size_t>(nx) * ny);
    ASSERT_EQ(in->GetRasterBand(1)->RasterIO(GF_Read, 0, 0, nx, ny, v.data(), nx, ny, GDT_Float32, 0, 0), CE_None);
    GDALDataset *out = GetGDALDriverManager()->GetDriverByName("GTiff")->Create(dst.c_str(), nx, ny, 1, GDT_Float32, nullptr);
    ASSERT_NE(out, nullptr);
    double gt[6];
    in->GetGeoTransform(gt);
    out->SetGeoTransform(gt);
    out->SetProjection(in->GetProjectionRef());
    for (int r = 0; r < ny; ++r)
        for (int c = 0; c < nx; ++c) v[static_cast<size_t>(r) * nx + c] = f(c, r, v[static_cast<size_t>(r) * nx + c]);
    ASSERT_EQ(out->GetRasterBand(1)->RasterIO(GF_Write, 0, 0, nx, ny, v.data(), nx, ny, GDT_Float32, 0, 0), CE_None);
    GDALClose(out);
    GDALClose(in);
}

}  // namespace

TEST_F(ExtractCli, HeightRasterGivesTheFacadeHeightsRobustToASpike) {
    // First run: the heights as attributes, written as a height map; its band 1 with other
    // heights (x 1.5) is the nDSM of the second run, whose side heights must follow it.
    const std::string base = "--roads '" + roads + "' --buildings '" + buildings + "' -o '" + out + "' -q";
    std::string log;
    ASSERT_EQ(run_cli(base + " --height-map '" + dir.file("h.tif") + "'", &log), 0) << log;
    derive_raster(dir.file("h.tif"), dir.file("ndsm.tif"), [](int c, int, float v) {
        return v * 1.5f + (c % 37 == 0 && v > 0 ? 60.0f : 0.0f);  // and a mast every 37 columns
    });
    ASSERT_EQ(run_cli(base + " --height-raster '" + dir.file("ndsm.tif") + "' --report '" + dir.file("q.json") + "'",
                      &log),
              0)
        << log;
    auto rows = read_arcs(out);
    ASSERT_EQ(rows.size(), 1u);
    EXPECT_EQ(rows[0].h_left_source, "raster");
    EXPECT_NEAR(rows[0].h_left_m, 31.5, 1e-4);  // 21 x 1.5, the masts outvoted
    EXPECT_NEAR(rows[0].h_right_m, 22.5, 1e-4);
    // The same from a DSM on a terrain 34 m up and its DTM.
    derive_raster(dir.file("ndsm.tif"), dir.file("dsm.tif"), [](int, int, float v) { return v + 34.0f; });
    derive_raster(dir.file("ndsm.tif"), dir.file("dtm.tif"), [](int, int, float) { return 34.0f; });
    ASSERT_EQ(run_cli(base + " --dsm '" + dir.file("dsm.tif") + "' --dtm '" + dir.file("dtm.tif") + "'", &log), 0)
        << log;
    rows = read_arcs(out);
    ASSERT_EQ(rows.size(), 1u);
    EXPECT_EQ(rows[0].h_right_source, "raster");
    EXPECT_NEAR(rows[0].h_right_m, 22.5, 1e-4);
    // Bad rasters and options: clear errors, the map untouched.
    std::ofstream(out, std::ios::binary) << good_bytes;
    std::ofstream(dir.file("not.tif")) << "not a raster";
    expect_fatal("--roads '" + roads + "' --buildings '" + buildings + "' --height-raster '" + dir.file("not.tif") + "'",
                 "not a raster");
    EXPECT_EQ(run_cli(base + " --dsm '" + dir.file("dsm.tif") + "'", &log), 2);
    EXPECT_NE(log.find("--dsm and --dtm go together"), std::string::npos) << log;
}
