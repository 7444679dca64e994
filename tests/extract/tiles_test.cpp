// Tiled extraction (--tile/--bbox with a halo) and utrench-merge: the merged map of the
// tiles must be the map of one run over all the data, arc by arc (same ids, geometry
// within 1 mm, attributes within 1e-6 m), on hand-built scenes and on the real extracts of
// Helsinki and Monaco (skipped when UT_DATA_DIR is absent), with tiles that cut many arcs.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <functional>
#include <cstdlib>
#include <map>
#include <set>
#include <thread>

#include <gdal_utils.h>
#include <nlohmann/json.hpp>

#include "urbantrench/extract/extract.hpp"
#include "scene.hpp"
#include "common/data_dir.hpp"

using namespace ut_test;
namespace ux = ut::extract;

namespace {

using ut_test::data_dir;

int run_merge(const std::string &args, std::string *output = nullptr) {
    return ut_test::run_tool(UT_MERGE_EXE, args, output);
}

// The web-mercator tile of a point by the textbook formula (OSM wiki, "Slippy map
// tilenames"), written apart from the extractor's: x from the longitude, y from
// ln(tan(lat) + sec(lat)).
void textbook_tile(double lon, double lat, int z, long &x, long &y) {
    const double n = std::pow(2.0, z), r = lat * M_PI / 180.0;
    x = static_cast<long>(std::floor((lon + 180.0) / 360.0 * n));
    y = static_cast<long>(std::floor((1.0 - std::log(std::tan(r) + 1.0 / std::cos(r)) / M_PI) / 2.0 * n));
}

struct Vertex {
    double lon, lat;
};

std::vector<Vertex> vertices_of(const std::string &wkt) {
    std::vector<Vertex> out;
    OGRGeometry *g = nullptr;
    OGRGeometryFactory::createFromWkt(wkt.c_str(), nullptr, &g);
    if (auto *ls = dynamic_cast<OGRLineString *>(g))
        for (int i = 0; i < ls->getNumPoints(); ++i) out.push_back({ls->getX(i), ls->getY(i)});
    delete g;
    return out;
}

// Every arc of `got` against `want` (matched by arc id): geometry within 1 mm, lengths and
// widths and heights within 1e-6 m, coverage within 1e-9, counts and words equal.
// Which arcs of the untiled map the tiles must hold: 1 must, 0 must not, -1 either (an arc
// whose midpoint lies within a few mm of the tiles' outer edge, where this test's midpoint
// and the extractor's may differ).
using Expectation = std::function<int(const ArcRow &)>;

void expect_same_maps(
    const std::string &want_path, const std::string &got_path,
    const Expectation &expected = [](const ArcRow &) { return 1; }) {
    const std::vector<ArcRow> all_want = read_arcs(want_path), got = read_arcs(got_path);
    ASSERT_FALSE(all_want.empty());
    std::map<long long, const ArcRow *> by_id;
    for (const ArcRow &r : got)
        ASSERT_TRUE(by_id.emplace(r.arc_id, &r).second) << "arc id twice: " << r.arc_id;
    std::vector<ArcRow> want;
    size_t either = 0, extra = 0;
    for (const ArcRow &w : all_want) {
        const int e = expected(w);
        if (e == 1) want.push_back(w);
        if (e == -1) {
            ++either;
            by_id.erase(w.arc_id);
        }
        if (e == 0 && by_id.count(w.arc_id) && ++extra <= 5)
            ADD_FAILURE() << "arc " << w.arc_id << " is not the tiles'";
    }
    EXPECT_EQ(extra, 0u);
    EXPECT_LE(either, 2u);
    EXPECT_EQ(by_id.size(), want.size());
    size_t missing = 0, differ = 0;
    for (const ArcRow &w : want) {
        auto it = by_id.find(w.arc_id);
        if (it == by_id.end()) {
            if (++missing <= 5)
                ADD_FAILURE() << "arc " << w.arc_id << " (" << w.name << ") missing: " << w.wkt;
            continue;
        }
        const ArcRow &g = *it->second;
        constexpr double kTolM = 1e-6, kTolGeomM = 1e-3, kTolShare = 1e-9;
        bool same =
            g.source_id == w.source_id && g.name == w.name && g.road_class == w.road_class &&
            std::fabs(g.length_m - w.length_m) <= kTolM && std::fabs(g.w_left_m - w.w_left_m) <= kTolM &&
            std::fabs(g.w_right_m - w.w_right_m) <= kTolM && std::fabs(g.h_left_m - w.h_left_m) <= kTolM &&
            std::fabs(g.h_right_m - w.h_right_m) <= kTolM &&
            std::fabs(g.coverage_left - w.coverage_left) <= kTolShare &&
            std::fabs(g.coverage_right - w.coverage_right) <= kTolShare && g.stations == w.stations &&
            g.stations_left == w.stations_left && g.stations_right == w.stations_right &&
            g.stations_inside == w.stations_inside && g.h_left_source == w.h_left_source &&
            g.h_right_source == w.h_right_source;
        const std::vector<Vertex> gv = vertices_of(g.wkt), wv = vertices_of(w.wkt);
        same = same && gv.size() == wv.size();
        for (size_t i = 0; same && i < gv.size(); ++i) {
            const double dy_m = (gv[i].lat - wv[i].lat) * 111320.0;
            const double dx_m = (gv[i].lon - wv[i].lon) * 111320.0 * std::cos(wv[i].lat * M_PI / 180.0);
            same = std::hypot(dx_m, dy_m) <= kTolGeomM;
        }
        if (!same && ++differ <= 5)
            ADD_FAILURE() << "arc " << w.arc_id << " differs:\n  untiled " << w.all_fields << "\n  tiled   "
                          << g.all_fields;
    }
    EXPECT_EQ(missing, 0u);
    EXPECT_EQ(differ, 0u);
}

// Arcs that leave the tile of their midpoint's zoom-z grid, i.e. that a tile edge cuts.
size_t arcs_cut_by_tiles(const std::string &map_path, int z) {
    size_t cut = 0;
    for (const ArcRow &r : read_arcs(map_path)) {
        std::set<std::pair<long, long>> tiles;
        for (const Vertex &v : vertices_of(r.wkt)) {
            long x = 0, y = 0;
            textbook_tile(v.lon, v.lat, z, x, y);
            tiles.insert({x, y});
        }
        if (tiles.size() > 1) ++cut;
    }
    return cut;
}

struct Survey {
    double default_height_m = 0;
    int metric_epsg = 0;
    double extent[4] = {0, 0, 0, 0};
};

Survey survey(const std::string &input_args) {
    std::string out;
    const int rc = run_cli(input_args + " --survey", &out);
    if (rc != 0) throw std::runtime_error("survey failed: " + out);
    const auto j = nlohmann::json::parse(out);
    Survey s;
    s.default_height_m = j.at("default_height_m").get<double>();
    s.metric_epsg = j.at("metric_epsg").get<int>();
    for (int i = 0; i < 4; ++i)
        s.extent[i] = j.at("roads_extent_deg").at(static_cast<size_t>(i)).get<double>();
    return s;
}

// The OSM driver's lines and multipolygons layers copied into a GeoPackage with GDAL's
// own translator (what `ogr2ogr -f GPKG out.gpkg in.osm.pbf lines multipolygons` does), so
// that each tile reads its part through the R-tree instead of parsing the whole PBF.
void osm_to_gpkg(const std::string &pbf, const std::string &gpkg) {
    GDALAllRegister();
    CPLSetConfigOption("OGR_INTERLEAVED_READING", "YES");
    GDALDatasetH src = GDALOpenEx(pbf.c_str(), GDAL_OF_VECTOR, nullptr, nullptr, nullptr);
    ASSERT_NE(src, nullptr);
    const char *argv[] = {"-f", "GPKG", "lines", "multipolygons", nullptr};
    GDALVectorTranslateOptions *o = GDALVectorTranslateOptionsNew(const_cast<char **>(argv), nullptr);
    int usage_error = 0;
    CPLPushErrorHandler(CPLQuietErrorHandler);  // the OSM driver's notes on odd rings
    GDALDatasetH dst = GDALVectorTranslate(gpkg.c_str(), nullptr, 1, &src, o, &usage_error);
    CPLPopErrorHandler();
    GDALVectorTranslateOptionsFree(o);
    ASSERT_NE(dst, nullptr);
    GDALClose(dst);
    GDALClose(src);
}

// Extracts every tile of zoom z over the extent, merges them; returns the merged path.
std::string tile_and_merge(const TempDir &d, const std::string &input_args, const Survey &s, int z,
                           const double bbox[4], size_t *tiles_run = nullptr) {
    long x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    ux::tile_of(bbox[0], bbox[3], z, x0, y0);  // north-west
    ux::tile_of(bbox[2], bbox[1], z, x1, y1);  // south-east
    std::string list;
    std::vector<std::pair<std::string, std::string>> runs;  // tile, command line
    size_t n = 0;
    char common[128];
    std::snprintf(common, sizeof common, " --default-height-m %.17g --metric-epsg %d -q --threads 1",
                  s.default_height_m, s.metric_epsg);
    for (long x = x0; x <= x1; ++x)
        for (long y = y0; y <= y1; ++y) {
            const std::string tile = std::to_string(z) + "/" + std::to_string(x) + "/" + std::to_string(y);
            const std::string out = d.file("t_" + std::to_string(x) + "_" + std::to_string(y) + ".gpkg");
            runs.emplace_back(tile, std::string("'") + UT_EXTRACT_EXE + "' " + input_args + " --tile " +
                                        tile + common + " -o '" + out + "' >'" + out + ".log' 2>&1");
            list += " '" + out + "'";
            ++n;
        }
    // Two at a time, as two workers would (the tiles are independent processes).
    std::atomic<size_t> next{0};
    std::vector<int> status(runs.size(), -1);
    auto worker = [&] {
        for (size_t i; (i = next++) < runs.size();) {
            const int rc = std::system(runs[i].second.c_str());
            status[i] = rc != -1 && WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
        }
    };
    std::thread other(worker);
    worker();
    other.join();
    for (size_t i = 0; i < runs.size(); ++i) {
        const std::string out_log = runs[i].second.substr(runs[i].second.rfind(">'") + 2);
        EXPECT_EQ(status[i], 0) << runs[i].first << ": " << file_bytes(out_log.substr(0, out_log.find('\'')));
    }
    if (tiles_run) *tiles_run = n;
    const std::string merged = d.file("merged.gpkg");
    std::string log;
    EXPECT_EQ(run_merge("-q -o '" + merged + "'" + list, &log), 0) << log;
    return merged;
}

// The arc's midpoint by length, in a local equirectangular plane (this test's own way).
Vertex midpoint_of(const std::vector<Vertex> &v) {
    const double k = std::cos(v.front().lat * M_PI / 180.0);
    double total = 0;
    for (size_t i = 1; i < v.size(); ++i)
        total += std::hypot((v[i].lon - v[i - 1].lon) * k, v[i].lat - v[i - 1].lat);
    double acc = 0;
    for (size_t i = 1; i < v.size(); ++i) {
        const double seg = std::hypot((v[i].lon - v[i - 1].lon) * k, v[i].lat - v[i - 1].lat);
        if (acc + seg >= 0.5 * total && seg > 0) {
            const double u = (0.5 * total - acc) / seg;
            return {v[i - 1].lon + u * (v[i].lon - v[i - 1].lon),
                    v[i - 1].lat + u * (v[i].lat - v[i - 1].lat)};
        }
        acc += seg;
    }
    return v.front();
}

// Tiles of zoom z over `bbox` (nullptr: the roads' whole extent) against the untiled map
// of the whole file.
void city_test(const std::string &pbf_name, int z, size_t min_cut, const double *subset = nullptr) {
    const std::string pbf = data_dir() + "/osm/" + pbf_name;
    if (!exists(pbf)) GTEST_SKIP() << "real data absent: " << pbf << " (set UT_DATA_DIR)";
    TempDir d;
    const std::string whole = d.file("whole.gpkg");
    std::string log;
    ASSERT_EQ(run_cli("--osm '" + pbf + "' -q -o '" + whole + "'", &log), 0) << log;
    const std::string gpkg = d.file("layers.gpkg");
    ASSERT_NO_FATAL_FAILURE(osm_to_gpkg(pbf, gpkg));
    // Surveyed from the copy (its default height must be the PBF's for the maps to agree),
    // hashed once for all the tiles.
    const std::string hashes = d.file("hashes.json");
    const Survey s = survey("--osm '" + gpkg + "' --hash-cache '" + hashes + "'");
    size_t tiles = 0;
    const double *bbox = subset ? subset : s.extent;
    const std::string merged =
        tile_and_merge(d, "--osm '" + gpkg + "' --hash-cache '" + hashes + "'", s, z, bbox, &tiles);
    long x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    textbook_tile(bbox[0], bbox[3], z, x0, y0);
    textbook_tile(bbox[2], bbox[1], z, x1, y1);
    const double n = std::pow(2.0, z);
    auto lat_of = [n](double y) { return std::atan(std::sinh(M_PI * (1 - 2 * y / n))) * 180 / M_PI; };
    const double west = static_cast<double>(x0) / n * 360 - 180,
                 east = static_cast<double>(x1 + 1) / n * 360 - 180, north = lat_of(static_cast<double>(y0)),
                 south = lat_of(static_cast<double>(y1 + 1));
    size_t inside = 0;
    const Expectation expected = [&](const ArcRow &r) {
        const Vertex m = midpoint_of(vertices_of(r.wkt));
        const double margin = 1e-7;  // about 1 cm
        if (m.lon > west + margin && m.lon < east - margin && m.lat > south + margin &&
            m.lat < north - margin) {
            ++inside;
            return 1;
        }
        if (m.lon < west - margin || m.lon > east + margin || m.lat < south - margin ||
            m.lat > north + margin)
            return 0;
        return -1;
    };
    expect_same_maps(whole, merged, expected);
    const size_t cut = arcs_cut_by_tiles(merged, z);
    std::printf("[%s] zoom %d: %zu tiles, %zu of the %zu arcs, %zu of them cut by a tile edge\n",
                pbf_name.c_str(), z, tiles, inside, read_arcs(whole).size(), cut);
    EXPECT_GE(cut, min_cut);
}

}  // namespace

TEST(Tiles, TileIndexIsTheTextbookOne) {
    const double pts[][2] = {{24.9384, 60.1699},   {7.4246, 43.7384}, {-74.006, 40.7128},
                             {151.2093, -33.8688}, {-179.99, -85.0},  {0.0, 0.0}};
    for (const auto &p : pts)
        for (int z : {0, 1, 5, 14, 16, 20}) {
            long x = 0, y = 0, tx = 0, ty = 0;
            ux::tile_of(p[0], p[1], z, x, y);
            textbook_tile(p[0], p[1], z, tx, ty);
            EXPECT_EQ(x, tx) << p[0] << "," << p[1] << " z" << z;
            EXPECT_EQ(y, ty) << p[0] << "," << p[1] << " z" << z;
            ux::Region r;
            ASSERT_TRUE(ux::tile_region(z, x, y, r));
            EXPECT_TRUE(r.owns(p[0], p[1]));
            EXPECT_LE(r.min_lon_deg, p[0]);
            EXPECT_GT(r.max_lon_deg, p[0]);
        }
    ux::Region r;
    ASSERT_TRUE(ux::parse_tile("1/1/0", r));
    EXPECT_DOUBLE_EQ(r.min_lon_deg, 0.0);
    EXPECT_DOUBLE_EQ(r.max_lon_deg, 180.0);
    EXPECT_DOUBLE_EQ(r.min_lat_deg, 0.0);
    EXPECT_NEAR(r.max_lat_deg, 85.0511287798, 1e-9);
    EXPECT_EQ(r.name(), "1/1/0");
}

TEST(Tiles, NeighbouringTilesOwnEveryPointOnce) {
    // Points on and near the shared edges of four z15 tiles: exactly one owns each.
    ux::Region a, b, c, e;
    ASSERT_TRUE(ux::tile_region(15, 18653, 9483, a));
    ASSERT_TRUE(ux::tile_region(15, 18654, 9483, b));
    ASSERT_TRUE(ux::tile_region(15, 18653, 9484, c));
    ASSERT_TRUE(ux::tile_region(15, 18654, 9484, e));
    const double lon = a.max_lon_deg, lat = a.min_lat_deg;  // the common corner
    for (double dx : {-1e-9, 0.0, 1e-9, 1e-4})
        for (double dy : {-1e-9, 0.0, 1e-9, -1e-4}) {
            const int owners = a.owns(lon + dx, lat + dy) + b.owns(lon + dx, lat + dy) +
                               c.owns(lon + dx, lat + dy) + e.owns(lon + dx, lat + dy);
            EXPECT_EQ(owners, 1) << dx << " " << dy;
        }
    // A box is half-open: its max edges belong to the neighbour.
    ux::Region box;
    ASSERT_TRUE(ux::parse_bbox("10,50,11,51", box));
    EXPECT_TRUE(box.owns(10, 50));
    EXPECT_FALSE(box.owns(11, 50.5));
    EXPECT_FALSE(box.owns(10.5, 51));
}

TEST(Tiles, BadRegionsAreRefusedByTheCli) {
    TempDir d;
    const std::string out = d.file("x.gpkg");
    std::string log;
    EXPECT_EQ(run_cli("--osm x.pbf --tile 14/1/ -o '" + out + "'", &log), 2);
    EXPECT_NE(log.find("Z/X/Y"), std::string::npos) << log;
    EXPECT_EQ(run_cli("--osm x.pbf --tile 3/8/0 -o '" + out + "'", &log), 2);
    EXPECT_NE(log.find("off the grid"), std::string::npos) << log;
    EXPECT_EQ(run_cli("--osm x.pbf --tile 30/0/0 -o '" + out + "'", &log), 2);
    EXPECT_EQ(run_cli("--osm x.pbf --bbox 11,50,10,51 -o '" + out + "'", &log), 2);
    EXPECT_NE(log.find("min must be below max"), std::string::npos) << log;
    EXPECT_EQ(run_cli("--osm x.pbf --bbox 1,2,3 -o '" + out + "'", &log), 2);
    EXPECT_EQ(run_cli("--osm x.pbf --tile 1/0/0 --bbox 0,0,1,1 -o '" + out + "'", &log), 2);
    EXPECT_EQ(run_cli("--osm x.pbf --halo-m 60 -o '" + out + "'", &log), 2);
    EXPECT_NE(log.find("--halo-m goes with"), std::string::npos) << log;
    EXPECT_EQ(run_cli("--osm x.pbf --tile 1/0/0 --halo-m -1 -o '" + out + "'", &log), 2);
    EXPECT_FALSE(exists(out));
}

namespace {

// A street grid 60 m apart with a building in every block: the arcs of the east-west
// streets between x = -53 and 7 cross the split line x = 0, facades stand on both sides of
// it, and one long arc with no node runs across it.
void write_grid_scene(const TempDir &d) {
    std::vector<SceneRoad> roads;
    long long id = 100;
    for (int k = -3; k <= 3; ++k) {
        SceneRoad ew{{}, "residential", "East-west", id++}, ns{{}, "residential", "North-south", id++};
        for (int m = -3; m <= 3; ++m) {
            ew.pts.push_back({60.0 * m + 7.0, 60.0 * k});  // a node at every crossing
            ns.pts.push_back({60.0 * k + 7.0, 60.0 * m});
        }
        roads.push_back(ew);
        roads.push_back(ns);
    }
    // One long road with no node near the split: a single arc from x=-170 to x=175.
    roads.push_back(SceneRoad{{{-170, 205}, {175, 205}}, "primary", "Long", id++});
    write_roads(d.file("roads.gpkg"), roads);
    std::vector<SceneBuilding> b;
    int n = 0;
    for (int i = -3; i < 3; ++i)
        for (int j = -3; j < 3; ++j) {
            const double x0 = 60.0 * i + 7.0 + 12.0, y0 = 60.0 * j + 10.0;
            const std::string h = (n++ % 3 == 0) ? "" : std::to_string(8 + (i * 7 + j * 3 + 30) % 17);
            b.push_back(box(x0, y0, x0 + 35.0, y0 + 38.0, h));
        }
    b.push_back(box(-160, 215, 170, 225, "30"));  // along the long road
    write_buildings(d.file("buildings.gpkg"), b);
}

// The lon/lat of the scene's local x = 0 line, the split between the two boxes.
double split_lon(const std::string &roads) {
    ux::MetricFrame f = ux::MetricFrame::from_epsg(32633);
    double lon = 0, lat = 0;
    f.to_lonlat(ux::XY{kOriginX, kOriginY}, lon, lat);
    (void)roads;
    return lon;
}

}  // namespace

TEST(Tiles, TwoBoxesMergedEqualOneRunOnAScene) {
    TempDir d;
    write_grid_scene(d);
    const std::string in =
        "--roads '" + d.file("roads.gpkg") + "' --buildings '" + d.file("buildings.gpkg") + "'";
    std::string log;
    ASSERT_EQ(run_cli(in + " -q -o '" + d.file("whole.gpkg") + "'", &log), 0) << log;
    const Survey s = survey(in);
    EXPECT_EQ(s.metric_epsg, 32633);
    const double lon = split_lon(d.file("roads.gpkg"));
    char west[200], east[200], common[100];
    std::snprintf(west, sizeof west, "--bbox %.12f,40,%.12f,60", lon - 1.0, lon);
    std::snprintf(east, sizeof east, "--bbox %.12f,40,%.12f,60", lon, lon + 1.0);
    std::snprintf(common, sizeof common, " --default-height-m %.17g --metric-epsg %d -q", s.default_height_m,
                  s.metric_epsg);
    ASSERT_EQ(run_cli(in + " " + west + common + " -o '" + d.file("w.gpkg") + "'", &log), 0) << log;
    ASSERT_EQ(run_cli(in + " " + east + common + " -o '" + d.file("e.gpkg") + "'", &log), 0) << log;
    const size_t nw = read_arcs(d.file("w.gpkg")).size(), ne = read_arcs(d.file("e.gpkg")).size();
    EXPECT_GT(nw, 10u);
    EXPECT_GT(ne, 10u);
    ASSERT_EQ(run_merge("-o '" + d.file("m.gpkg") + "' '" + d.file("w.gpkg") + "' '" + d.file("e.gpkg") + "'",
                        &log),
              0)
        << log;
    EXPECT_NE(log.find("from 2 tiles"), std::string::npos) << log;
    expect_same_maps(d.file("whole.gpkg"), d.file("m.gpkg"));

    // The merged map lists its tiles, has the R-tree, and the SDK-facing tables.
    GDALDataset *ds = static_cast<GDALDataset *>(
        GDALOpenEx(d.file("m.gpkg").c_str(), GDAL_OF_VECTOR | GDAL_OF_READONLY, nullptr, nullptr, nullptr));
    ASSERT_NE(ds, nullptr);
    std::map<std::string, std::string> meta;
    OGRLayer *res = ds->ExecuteSQL("SELECT key, value FROM ut_metadata", nullptr, nullptr);
    ASSERT_NE(res, nullptr);
    for (auto &f : *res) meta[f->GetFieldAsString(0)] = f->GetFieldAsString(1);
    ds->ReleaseResultSet(res);
    EXPECT_EQ(meta["merge.tiles"], "2");
    EXPECT_EQ(meta["merge.arcs"], std::to_string(nw + ne));
    EXPECT_NE(meta["merge.tile.000001"].find("w.gpkg"), std::string::npos);
    EXPECT_NE(meta["merge.tile.000002"].find("e.gpkg"), std::string::npos);
    EXPECT_EQ(meta["layout_version_major"], "1");
    EXPECT_EQ(meta.count("param.region"), 0u);
    res = ds->ExecuteSQL("SELECT COUNT(*) FROM ut_inputs WHERE role = 'tile'", nullptr, nullptr);
    ASSERT_NE(res, nullptr);
    for (auto &f : *res) EXPECT_EQ(f->GetFieldAsInteger64(0), 2);
    ds->ReleaseResultSet(res);
    res = ds->ExecuteSQL("SELECT COUNT(*) FROM rtree_ut_arcs_geom", nullptr, nullptr);
    ASSERT_NE(res, nullptr);
    for (auto &f : *res) EXPECT_EQ(f->GetFieldAsInteger64(0), static_cast<GIntBig>(nw + ne));
    ds->ReleaseResultSet(res);
    GDALClose(ds);

    // A halo shorter than the cast is refused: casts near the edge would miss facades.
    EXPECT_EQ(run_cli(in + " " + west + common + " --halo-m 20 -o '" + d.file("x.gpkg") + "'", &log), 1);
    EXPECT_NE(log.find("shorter than the cast"), std::string::npos) << log;
}

TEST(Tiles, MergeRefusesWhatIsNotOneTiling) {
    TempDir d;
    write_grid_scene(d);
    const std::string in =
        "--roads '" + d.file("roads.gpkg") + "' --buildings '" + d.file("buildings.gpkg") + "'";
    const double lon = split_lon(d.file("roads.gpkg"));
    char west[200], east[200], wide[200];
    std::snprintf(west, sizeof west, "--bbox %.12f,40,%.12f,60", lon - 1.0, lon);
    std::snprintf(east, sizeof east, "--bbox %.12f,40,%.12f,60", lon, lon + 1.0);
    std::snprintf(wide, sizeof wide, "--bbox %.12f,40,%.12f,60", lon - 0.5, lon + 0.5);
    std::string log;
    ASSERT_EQ(run_cli(in + " " + west + " --default-height-m 12 -q -o '" + d.file("w.gpkg") + "'", &log), 0)
        << log;
    ASSERT_EQ(run_cli(in + " " + east + " --default-height-m 12 -q -o '" + d.file("e.gpkg") + "'", &log), 0)
        << log;
    ASSERT_EQ(run_cli(in + " " + east + " --default-height-m 9 -q -o '" + d.file("e9.gpkg") + "'", &log), 0)
        << log;
    ASSERT_EQ(run_cli(in + " " + wide + " --default-height-m 12 -q -o '" + d.file("wide.gpkg") + "'", &log),
              0)
        << log;
    ASSERT_EQ(run_cli(in + " -q -o '" + d.file("whole.gpkg") + "'", &log), 0) << log;
    const std::string out = d.file("m.gpkg");
    auto q = [&](const std::string &name) { return " '" + d.file(name) + "'"; };

    EXPECT_EQ(run_merge("-o '" + out + "'" + q("w.gpkg") + q("e9.gpkg"), &log), 1);
    EXPECT_NE(log.find("param.default_height_m"), std::string::npos) << log;
    EXPECT_EQ(run_merge("-o '" + out + "'" + q("w.gpkg") + q("wide.gpkg"), &log), 1);
    EXPECT_NE(log.find("overlap"), std::string::npos) << log;
    EXPECT_EQ(run_merge("-o '" + out + "'" + q("w.gpkg") + q("w.gpkg"), &log), 1);
    EXPECT_NE(log.find("overlap"), std::string::npos) << log;
    EXPECT_EQ(run_merge("-o '" + out + "'" + q("w.gpkg") + q("whole.gpkg"), &log), 1);
    EXPECT_NE(log.find("not a tile map"), std::string::npos) << log;
    EXPECT_EQ(run_merge("-o '" + out + "'" + q("w.gpkg") + q("missing.gpkg"), &log), 1);
    EXPECT_NE(log.find("no such file"), std::string::npos) << log;
    EXPECT_EQ(run_merge("-o '" + out + "'" + q("w.gpkg") + q("roads.gpkg"), &log), 1);
    EXPECT_NE(log.find("ut_arcs"), std::string::npos) << log;
    EXPECT_EQ(run_merge("-o /dev/null" + q("w.gpkg") + q("e.gpkg"), &log), 1);
    EXPECT_EQ(run_merge("-o '" + out + "'", &log), 2);
    EXPECT_FALSE(exists(out));
    // A refused merge leaves an existing map as it was, and no temp file.
    ASSERT_EQ(run_merge("-q -o '" + out + "'" + q("w.gpkg") + q("e.gpkg"), &log), 0) << log;
    const std::string before = file_bytes(out);
    EXPECT_EQ(run_merge("-o '" + out + "'" + q("w.gpkg") + q("wide.gpkg"), &log), 1);
    EXPECT_EQ(file_bytes(out), before);
    for (const std::string &name : d.list()) EXPECT_EQ(name.find(".tmp"), std::string::npos) << name;
}

TEST(Tiles, AnEmptyTileIsAnEmptyMap) {
    TempDir d;
    write_grid_scene(d);
    const std::string in =
        "--roads '" + d.file("roads.gpkg") + "' --buildings '" + d.file("buildings.gpkg") + "'";
    std::string log;
    ASSERT_EQ(
        run_cli(in + " --bbox 100,10,101,11 --metric-epsg 32633 -q -o '" + d.file("empty.gpkg") + "'", &log),
        0)
        << log;
    EXPECT_TRUE(exists(d.file("empty.gpkg")));
    EXPECT_TRUE(read_arcs(d.file("empty.gpkg")).empty());
}

TEST(Tiles, HelsinkiTiledEqualsUntiled) {
    city_test("helsinki-center-2019.osm.pbf", 16, 80);
}

// Monaco's extract reaches far into France (112 zoom-15 tiles, mostly empty): the tiles over
// the principality and Beausoleil, against the map of the whole file.
TEST(Tiles, MonacoTiledEqualsUntiled) {
    const double centre[4] = {7.405, 43.725, 7.44, 43.75};
    city_test("monaco-2016.osm.pbf", 15, 100, centre);
}

// A tile that reads no building (no arc of its own) still records the parameters a read
// would have used (here the render_height filler 3.66 m), so it merges with its neighbours.
TEST(Tiles, AnEmptyTileMergesWithItsNeighbours) {
    TempDir d;
    write_grid_scene(d);
    {
        GDALDataset *ds = create_vector(d.file("rb.gpkg"), "GPKG");
        ASSERT_NE(ds, nullptr);
        OGRSpatialReference srs;
        srs.importFromEPSG(32633);
        srs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
        OGRLayer *l = ds->CreateLayer("building", &srs, wkbPolygon, nullptr);
        OGRFieldDefn h("render_height", OFTReal);
        l->CreateField(&h);
        for (int i = -3; i < 3; ++i) {
            OGRFeature f(l->GetLayerDefn());
            f.SetField("render_height", i % 2 ? 3.66 : 15.0);
            OGRPolygon poly;
            auto *ring = new OGRLinearRing();
            const double x0 = kOriginX + 60.0 * i + 19.0, y0 = kOriginY + 10.0;
            ring->addPoint(x0, y0);
            ring->addPoint(x0 + 35, y0);
            ring->addPoint(x0 + 35, y0 + 38);
            ring->addPoint(x0, y0 + 38);
            ring->closeRings();
            poly.addRingDirectly(ring);
            f.SetGeometry(&poly);
            ASSERT_EQ(l->CreateFeature(&f), OGRERR_NONE);
        }
        GDALClose(ds);
    }
    const std::string in = "--roads '" + d.file("roads.gpkg") + "' --buildings '" + d.file("rb.gpkg") + "'";
    const double lon = split_lon(d.file("roads.gpkg"));
    char west[200], far_east[200];
    std::snprintf(west, sizeof west, "--bbox %.12f,40,%.12f,60", lon - 1.0, lon);
    std::snprintf(far_east, sizeof far_east, "--bbox %.12f,40,%.12f,60", lon + 1.0, lon + 2.0);
    std::string log;
    const std::string common = " --default-height-m 12 --metric-epsg 32633 -q";
    ASSERT_EQ(run_cli(in + " " + west + common + " -o '" + d.file("w.gpkg") + "'", &log), 0) << log;
    ASSERT_EQ(run_cli(in + " " + far_east + common + " -o '" + d.file("e.gpkg") + "'", &log), 0) << log;
    EXPECT_TRUE(read_arcs(d.file("e.gpkg")).empty());
    EXPECT_EQ(run_merge("-o '" + d.file("m.gpkg") + "' '" + d.file("w.gpkg") + "' '" + d.file("e.gpkg") + "'",
                        &log),
              0)
        << log;
    EXPECT_EQ(read_arcs(d.file("m.gpkg")).size(), read_arcs(d.file("w.gpkg")).size());
}

namespace {

// The rows of ut_openings, sorted, one string each (17 digits), read with GDAL.
std::vector<std::string> opening_rows(const std::string &path) {
    std::vector<std::string> rows;
    GDALDataset *ds = static_cast<GDALDataset *>(
        GDALOpenEx(path.c_str(), GDAL_OF_VECTOR | GDAL_OF_READONLY, nullptr, nullptr, nullptr));
    if (!ds) return rows;
    OGRLayer *res = ds->ExecuteSQL(
        "SELECT arc_id, side, printf('%.9f', start_m), printf('%.9f', end_m), node, cross_arc_id FROM ut_openings",
        nullptr, nullptr);
    if (res) {
        for (auto &f : *res) {
            std::string r;
            for (int i = 0; i < 6; ++i) r += std::string(f->GetFieldAsString(i)) + ";";
            rows.push_back(r);
        }
        ds->ReleaseResultSet(res);
    }
    GDALClose(ds);
    std::sort(rows.begin(), rows.end());
    return rows;
}

}  // namespace

TEST(Tiles, TwoBoxesMergedHaveTheOpeningsOfOneRun) {
    // A node on the tiles' edge gets the openings an untiled run gives it: each tile casts the
    // neighbour's arcs that meet its own as cross streets, and the merge copies the rows.
    TempDir d;
    write_grid_scene(d);
    const std::string in = "--roads '" + d.file("roads.gpkg") + "' --buildings '" + d.file("buildings.gpkg") +
                           "' --openings";
    std::string log;
    ASSERT_EQ(run_cli(in + " -q -o '" + d.file("whole.gpkg") + "'", &log), 0) << log;
    const Survey s = survey(in);
    const double lon = split_lon(d.file("roads.gpkg"));
    char west[200], east[200], common[100];
    std::snprintf(west, sizeof west, "--bbox %.12f,40,%.12f,60", lon - 1.0, lon);
    std::snprintf(east, sizeof east, "--bbox %.12f,40,%.12f,60", lon, lon + 1.0);
    std::snprintf(common, sizeof common, " --default-height-m %.17g --metric-epsg %d -q", s.default_height_m,
                  s.metric_epsg);
    ASSERT_EQ(run_cli(in + " " + west + common + " -o '" + d.file("w.gpkg") + "'", &log), 0) << log;
    ASSERT_EQ(run_cli(in + " " + east + common + " -o '" + d.file("e.gpkg") + "'", &log), 0) << log;
    ASSERT_EQ(run_merge("-o '" + d.file("m.gpkg") + "' '" + d.file("w.gpkg") + "' '" + d.file("e.gpkg") + "'",
                        &log),
              0)
        << log;
    const std::vector<std::string> whole = opening_rows(d.file("whole.gpkg"));
    EXPECT_GT(whole.size(), 10u);
    EXPECT_EQ(opening_rows(d.file("m.gpkg")), whole);
}
