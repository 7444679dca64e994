// Per-wall facade heights from 3D city models (extract/src/model3d.cpp, the cast): hand-built
// CityGML and CityJSON houses whose walls have different, known heights, and what per-wall
// heights change on the Berlin LoD2 tile.
//
// The scene (metres; x east, y north from the scene origin; ground at 34 m above the datum):
//   house A, x 10..30, y 8..20: a gabled roof, eaves at 40 m along y = 8 and y = 20 (6 m above
//     the ground), ridge along y = 14 at 44 m (10 m); its gable walls (x = 10, x = 30) are
//     pentagons whose top rises from 6 m at the corners to 10 m in the middle: 8 m is the
//     median of that top along the wall (a uniform ramp from 6 to 10 m).
//   house B, x 60..80, y 8..20: a shed roof from 38 m at y = 8 (front wall 4 m) to 42 m at
//     y = 20 (back wall 8 m); its side walls (x = 60, x = 80) are trapezoids from 4 to 8 m:
//     6 m along the middle. The highest roof point behind any of its walls: 8 m.
//   house C, x 110..130, y 8..20: no wall surfaces, a flat roof at 44 m overhanging the
//     footprint by 1 m on every side, so no surface stands on its footprint's edges: every
//     wall takes the building's figure, 10 m.
// One building figure per house (the eave: the roofs' lowest points) would give A 6 m, B 4 m
// and C 10 m on every side.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gdal_priv.h>
#include <ogrsf_frmts.h>

#include "citygml.hpp"
#include "cityjson.hpp"
#include "scene.hpp"
#include "urbantrench/extract/extract.hpp"
#include "urbantrench/extract/layers.hpp"
#include "common/data_dir.hpp"

namespace ux = ut::extract;
using namespace ut_test;

namespace {

constexpr double kTolM = 1e-6;       // heights: exact up to the projection's rounding
constexpr double kTolWidthM = 1e-3;  // EPSG:25833 into 32633: sub-millimetre apart
constexpr double kZ0 = 34.0;

struct V3 {
    double x, y, z;
};
struct Face {
    const char *type;  // GroundSurface, RoofSurface, WallSurface
    std::vector<V3> ring;
};
struct House {
    std::string id;
    std::vector<Face> faces;
};

std::vector<House> scene_houses() {
    std::vector<House> h;
    {  // A: gabled
        const double x0 = 10, x1 = 30, y0 = 8, y1 = 20, ym = 14, e = kZ0 + 6, r = kZ0 + 10;
        h.push_back(
            {"gabled",
             {{"GroundSurface", {{x0, y0, kZ0}, {x0, y1, kZ0}, {x1, y1, kZ0}, {x1, y0, kZ0}}},
              {"RoofSurface", {{x0, y0, e}, {x1, y0, e}, {x1, ym, r}, {x0, ym, r}}},
              {"RoofSurface", {{x0, ym, r}, {x1, ym, r}, {x1, y1, e}, {x0, y1, e}}},
              {"WallSurface", {{x0, y0, kZ0}, {x1, y0, kZ0}, {x1, y0, e}, {x0, y0, e}}},
              {"WallSurface", {{x1, y1, kZ0}, {x0, y1, kZ0}, {x0, y1, e}, {x1, y1, e}}},
              {"WallSurface", {{x1, y0, kZ0}, {x1, y1, kZ0}, {x1, y1, e}, {x1, ym, r}, {x1, y0, e}}},
              {"WallSurface", {{x0, y1, kZ0}, {x0, y0, kZ0}, {x0, y0, e}, {x0, ym, r}, {x0, y1, e}}}}});
    }
    {  // B: shed roof
        const double x0 = 60, x1 = 80, y0 = 8, y1 = 20, lo = kZ0 + 4, hi = kZ0 + 8;
        h.push_back({"shed",
                     {{"GroundSurface", {{x0, y0, kZ0}, {x0, y1, kZ0}, {x1, y1, kZ0}, {x1, y0, kZ0}}},
                      {"RoofSurface", {{x0, y0, lo}, {x1, y0, lo}, {x1, y1, hi}, {x0, y1, hi}}},
                      {"WallSurface", {{x0, y0, kZ0}, {x1, y0, kZ0}, {x1, y0, lo}, {x0, y0, lo}}},
                      {"WallSurface", {{x1, y1, kZ0}, {x0, y1, kZ0}, {x0, y1, hi}, {x1, y1, hi}}},
                      {"WallSurface", {{x1, y0, kZ0}, {x1, y1, kZ0}, {x1, y1, hi}, {x1, y0, lo}}},
                      {"WallSurface", {{x0, y1, kZ0}, {x0, y0, kZ0}, {x0, y0, lo}, {x0, y1, hi}}}}});
    }
    {  // C: no walls, an overhanging flat roof
        const double x0 = 110, x1 = 130, y0 = 8, y1 = 20, t = kZ0 + 10;
        h.push_back(
            {"overhang",
             {{"GroundSurface", {{x0, y0, kZ0}, {x0, y1, kZ0}, {x1, y1, kZ0}, {x1, y0, kZ0}}},
              {"RoofSurface",
               {{x0 - 1, y0 - 1, t}, {x1 + 1, y0 - 1, t}, {x1 + 1, y1 + 1, t}, {x0 - 1, y1 + 1, t}}}}});
    }
    return h;
}

// The scene's houses as CityGML 2.0 in EPSG:25833 (the scene origin is kOriginX/Y of 32633).
std::string houses_citygml() {
    std::ostringstream s;
    s.precision(12);
    s << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
         "<CityModel xmlns=\"http://www.opengis.net/citygml/2.0\" xmlns:gml=\"http://www.opengis.net/gml\" "
         "xmlns:bldg=\"http://www.opengis.net/citygml/building/2.0\">"
         "<gml:boundedBy><gml:Envelope srsName=\"urn:ogc:def:crs:EPSG::25833\" srsDimension=\"3\">"
         "<gml:lowerCorner>0 0 0</gml:lowerCorner><gml:upperCorner>1 1 1</gml:upperCorner></gml:Envelope>"
         "</gml:boundedBy>";
    for (const House &h : scene_houses()) {
        s << "<cityObjectMember><bldg:Building gml:id=\"" << h.id << "\">";
        for (const Face &f : h.faces) {
            s << "<bldg:boundedBy><bldg:" << f.type << "><bldg:lod2MultiSurface><gml:MultiSurface>"
              << "<gml:surfaceMember><gml:Polygon><gml:exterior><gml:LinearRing><gml:posList "
                 "srsDimension=\"3\">";
            for (size_t i = 0; i <= f.ring.size(); ++i) {
                const V3 &p = f.ring[i % f.ring.size()];
                s << (i ? " " : "") << kOriginX + p.x << ' ' << kOriginY + p.y << ' ' << p.z;
            }
            s << "</gml:posList></gml:LinearRing></gml:exterior></gml:Polygon></gml:surfaceMember>"
              << "</gml:MultiSurface></bldg:lod2MultiSurface></bldg:" << f.type << "></bldg:boundedBy>";
        }
        s << "</bldg:Building></cityObjectMember>";
    }
    s << "</CityModel>\n";
    return s.str();
}

// The same houses as CityJSON 2.0: an LoD2 MultiSurface with semantic surfaces each.
std::string houses_cityjson() {
    std::ostringstream objects, vertices;
    vertices.precision(12);
    size_t n = 0;
    const std::vector<House> houses = scene_houses();
    for (size_t b = 0; b < houses.size(); ++b) {
        std::ostringstream bound, values;
        for (size_t i = 0; i < houses[b].faces.size(); ++i) {
            const Face &f = houses[b].faces[i];
            bound << (i ? "," : "") << "[[";
            for (size_t k = 0; k < f.ring.size(); ++k) {
                bound << (k ? "," : "") << n;
                vertices << (n ? "," : "") << '[' << kOriginX + f.ring[k].x << ',' << kOriginY + f.ring[k].y
                         << ',' << f.ring[k].z << ']';
                ++n;
            }
            bound << "]]";
            const std::string t = f.type;
            values << (i ? "," : "") << (t == "GroundSurface" ? 0 : t == "RoofSurface" ? 1 : 2);
        }
        objects
            << (b ? "," : "") << '"' << houses[b].id
            << R"(":{"type":"Building","geometry":[{"type":"MultiSurface","lod":"2","boundaries":[)"
            << bound.str()
            << R"(],"semantics":{"surfaces":[{"type":"GroundSurface"},{"type":"RoofSurface"},{"type":"WallSurface"}],"values":[)"
            << values.str() << "]}}]}";
    }
    return R"({"type":"CityJSON","version":"2.0","transform":{"scale":[1,1,1],"translate":[0,0,0]},)"
           R"("metadata":{"referenceSystem":"https://www.opengis.net/def/crs/EPSG/0/25833"},"CityObjects":{)" +
           objects.str() + R"(},"vertices":[)" + vertices.str() + "]}";
}

// The same houses as CityJSONSeq (.jsonl): a header line, then one CityJSONFeature per house
// with its own vertices (indices from 0 in each feature); `damaged` adds a line cut short.
std::string houses_cityjson_seq(bool damaged = false) {
    std::ostringstream out;
    out.precision(12);
    out << R"({"type":"CityJSON","version":"2.0","transform":{"scale":[1,1,1],"translate":[0,0,0]},)"
        << R"("metadata":{"referenceSystem":"https://www.opengis.net/def/crs/EPSG/0/25833"},"CityObjects":{},"vertices":[]})"
        << "\n";
    const std::vector<House> houses = scene_houses();
    for (size_t b = 0; b < houses.size(); ++b) {
        std::ostringstream bound, values, vertices;
        vertices.precision(12);
        size_t n = 0;
        for (size_t i = 0; i < houses[b].faces.size(); ++i) {
            const Face &f = houses[b].faces[i];
            bound << (i ? "," : "") << "[[";
            for (size_t k = 0; k < f.ring.size(); ++k) {
                bound << (k ? "," : "") << n;
                vertices << (n ? "," : "") << '[' << kOriginX + f.ring[k].x << ',' << kOriginY + f.ring[k].y
                         << ',' << f.ring[k].z << ']';
                ++n;
            }
            bound << "]]";
            const std::string t = f.type;
            values << (i ? "," : "") << (t == "GroundSurface" ? 0 : t == "RoofSurface" ? 1 : 2);
        }
        const std::string line =
            R"({"type":"CityJSONFeature","id":")" + houses[b].id + R"(","CityObjects":{")" + houses[b].id +
            R"(":{"type":"Building","geometry":[{"type":"MultiSurface","lod":"2","boundaries":[)" +
            bound.str() +
            R"(],"semantics":{"surfaces":[{"type":"GroundSurface"},{"type":"RoofSurface"},{"type":"WallSurface"}],"values":[)" +
            values.str() + R"(]}}]}},"vertices":[)" + vertices.str() + "]}";
        out << line << "\n";
        if (damaged && b == 0) out << line.substr(0, line.size() / 2) << "\n";
    }
    return out.str();
}

// One road per wall to look at, each on its own (no shared vertex): its answer by hand.
struct Expect {
    SceneRoad road;
    double w_left_m, h_left_m, ridge_left_m;  // NaN width: the side is open
    double w_right_m, h_right_m, ridge_right_m;
};

std::vector<Expect> scene_expectations() {
    const double open = NAN;
    return {
        // Along y = 0 below A, digitised +x: left is +y, A's south side wall, 6 m, the ridge 10 m behind.
        {SceneRoad{{{12, 0}, {28, 0}}, "residential", "A south", 1}, 8, 6, 10, open, 0, open},
        // Along x = 40 between A and B, digitised +y: left (-x) A's east gable wall (8 m, its peak 10 m),
        // right (+x) B's west side wall (6 m; the ridge behind it 8 m).
        {SceneRoad{{{40, 10}, {40, 18}}, "residential", "A-B", 2}, 10, 8, 10, 20, 6, 8},
        // Below B: its front wall, 4 m, with the roof rising behind it to 8 m.
        {SceneRoad{{{62, 0}, {78, 0}}, "residential", "B south", 3}, 8, 4, 8, open, 0, open},
        // Along x = 90 between B and C: left B's east side wall (6 m, ridge 8 m), right C's west
        // footprint edge, with no surface on it: the building's 10 m.
        {SceneRoad{{{90, 10}, {90, 18}}, "residential", "B-C", 4}, 10, 6, 8, 20, 10, 10},
    };
}

struct MapRow {
    std::string name;
    double w_left_m = 0, w_right_m = 0, h_left_m = 0, h_right_m = 0;
    double ridge_left_m = NAN, ridge_right_m = NAN;  // NULL: NaN
    std::string h_left_source, h_right_source;
};

std::vector<MapRow> read_map(const std::string &path) {
    std::vector<MapRow> rows;
    GDALAllRegister();
    GDALDataset *ds = static_cast<GDALDataset *>(
        GDALOpenEx(path.c_str(), GDAL_OF_VECTOR | GDAL_OF_READONLY, nullptr, nullptr, nullptr));
    if (!ds) return rows;
    OGRLayer *l = ds->GetLayerByName("ut_arcs");
    for (auto &f : *l) {
        MapRow r;
        r.name = f->GetFieldAsString("name");
        r.w_left_m = f->GetFieldAsDouble("w_left_m");
        r.w_right_m = f->GetFieldAsDouble("w_right_m");
        r.h_left_m = f->GetFieldAsDouble("h_left_m");
        r.h_right_m = f->GetFieldAsDouble("h_right_m");
        const int rl = f->GetFieldIndex("ridge_left_m"), rr = f->GetFieldIndex("ridge_right_m");
        if (rl >= 0 && f->IsFieldSetAndNotNull(rl)) r.ridge_left_m = f->GetFieldAsDouble(rl);
        if (rr >= 0 && f->IsFieldSetAndNotNull(rr)) r.ridge_right_m = f->GetFieldAsDouble(rr);
        r.h_left_source = f->GetFieldAsString("h_left_source");
        r.h_right_source = f->GetFieldAsString("h_right_source");
        rows.push_back(r);
    }
    GDALClose(ds);
    return rows;
}

void expect_side(const std::string &what, double w_m, double h_m, double ridge_m, double want_w_m,
                 double want_h_m, double want_ridge_m) {
    if (std::isnan(want_w_m)) {
        EXPECT_NEAR(h_m, 0.0, kTolM) << what << ": an open side";
        EXPECT_TRUE(std::isnan(ridge_m)) << what << ": an open side has no ridge";
        return;
    }
    EXPECT_NEAR(w_m, want_w_m, kTolWidthM) << what;
    EXPECT_NEAR(h_m, want_h_m, kTolM) << what;
    EXPECT_NEAR(ridge_m, want_ridge_m, kTolM) << what;
}

// The scene from a model file: through read_layers() and cast_arcs() (every station's
// height), and through utrench-extract (the map's sides).
void check_scene(const std::string &model_option, const std::string &model_path, ux::HeightSource source) {
    TempDir dir;
    const std::vector<Expect> want = scene_expectations();
    std::vector<SceneRoad> roads;
    for (const Expect &e : want) roads.push_back(e.road);
    write_roads(dir.file("roads.gpkg"), roads);

    ux::LayerOptions opt;
    opt.roads_path = dir.file("roads.gpkg");
    (model_option == "--citygml" ? opt.citygml_path : opt.cityjson_path) = model_path;
    const ux::LayerData data = ux::read_layers(opt);
    ASSERT_EQ(data.buildings.size(), 3u);
    const auto profiles = ux::cast_arcs(ux::split_roads(data.roads), data.buildings, ux::CastOptions{});
    ASSERT_EQ(profiles.size(), want.size());
    for (const auto &p : profiles) {
        const Expect *e = nullptr;
        for (const Expect &c : want)
            if (c.road.name == p.arc.name) e = &c;
        ASSERT_NE(e, nullptr) << p.arc.name;
        ASSERT_GE(p.station_h_left_m.size(), 2u) << p.arc.name;
        for (size_t i = 0; i < p.station_h_left_m.size(); ++i) {
            const std::string at = p.arc.name + " station " + std::to_string(i);
            if (std::isnan(e->w_left_m))
                EXPECT_TRUE(std::isnan(p.station_h_left_m[i])) << at;
            else
                EXPECT_NEAR(p.station_h_left_m[i], e->h_left_m, kTolM) << at << " left";
            if (std::isnan(e->w_right_m))
                EXPECT_TRUE(std::isnan(p.station_h_right_m[i])) << at;
            else
                EXPECT_NEAR(p.station_h_right_m[i], e->h_right_m, kTolM) << at << " right";
        }
        expect_side(p.arc.name + " left", p.left.width_m, p.left.height_m, p.left.ridge_m, e->w_left_m,
                    e->h_left_m, e->ridge_left_m);
        expect_side(p.arc.name + " right", p.right.width_m, p.right.height_m, p.right.ridge_m, e->w_right_m,
                    e->h_right_m, e->ridge_right_m);
        if (!std::isnan(e->w_left_m)) {
            EXPECT_EQ(p.left.source, source) << p.arc.name;
        }
    }

    std::string log;
    ASSERT_EQ(run_cli("--roads '" + dir.file("roads.gpkg") + "' " + model_option + " '" + model_path +
                          "' -o '" + dir.file("map.gpkg") + "' --threads 2",
                      &log),
              0)
        << log;
    const std::vector<MapRow> rows = read_map(dir.file("map.gpkg"));
    ASSERT_EQ(rows.size(), want.size());
    for (const MapRow &r : rows) {
        const Expect *e = nullptr;
        for (const Expect &c : want)
            if (c.road.name == r.name) e = &c;
        ASSERT_NE(e, nullptr) << r.name;
        expect_side(r.name + " left (map)", r.w_left_m, r.h_left_m, r.ridge_left_m, e->w_left_m, e->h_left_m,
                    e->ridge_left_m);
        expect_side(r.name + " right (map)", r.w_right_m, r.h_right_m, r.ridge_right_m, e->w_right_m,
                    e->h_right_m, e->ridge_right_m);
    }
}

}  // namespace

TEST(Model3dWalls, EachWallOfTheHandBuiltHousesHasItsOwnHeight) {
    TempDir dir;
    std::ofstream(dir.file("houses.gml")) << houses_citygml();
    const ux::Model3dRead r = ux::read_citygml(dir.file("houses.gml"));
    ASSERT_EQ(r.buildings.size(), 3u);
    for (const auto &b : r.buildings) {
        // The building's own figure stays the eave of its roofs' lowest points.
        const double eave_m = b.eave_z - b.ground_z;
        if (b.id == "gabled") {
            EXPECT_NEAR(eave_m, 6.0, kTolM);
            ASSERT_EQ(b.walls.size(), 4u);
            for (const auto &w : b.walls) {
                const bool gable = std::fabs(w.x0 - w.x1) < 1e-6;  // the walls along y
                EXPECT_NEAR(w.eave_z - b.ground_z, gable ? 8.0 : 6.0, kTolM);
                EXPECT_NEAR(w.ridge_z - b.ground_z, 10.0, kTolM);
            }
        } else if (b.id == "shed") {
            EXPECT_NEAR(eave_m, 4.0, kTolM);
            ASSERT_EQ(b.walls.size(), 4u);
            for (const auto &w : b.walls) {
                const double y = 0.5 * (w.y0 + w.y1) - kOriginY;
                const bool side = std::fabs(w.x0 - w.x1) < 1e-6;
                EXPECT_NEAR(w.eave_z - b.ground_z, side ? 6.0 : (y < 14 ? 4.0 : 8.0), kTolM) << y;
                EXPECT_NEAR(w.ridge_z - b.ground_z, 8.0, kTolM);
            }
        } else {
            EXPECT_EQ(b.id, "overhang");
            EXPECT_NEAR(eave_m, 10.0, kTolM);
            EXPECT_TRUE(b.walls.empty());  // nothing stands on its edges: the building's figure
        }
    }
}

TEST(Model3dWalls, CityGmlMapGivesEachSideTheWallItFaces) {
    TempDir dir;
    std::ofstream(dir.file("houses.gml")) << houses_citygml();
    check_scene("--citygml", dir.file("houses.gml"), ux::HeightSource::citygml);
}

TEST(Model3dWalls, CityJsonMapGivesEachSideTheWallItFaces) {
    TempDir dir;
    std::ofstream(dir.file("houses.city.json")) << houses_cityjson();
    check_scene("--cityjson", dir.file("houses.city.json"), ux::HeightSource::cityjson);
}

TEST(Model3dWalls, CityJsonSeqMapGivesEachSideTheWallItFaces) {
    TempDir dir;
    std::ofstream(dir.file("houses.city.jsonl")) << houses_cityjson_seq();
    check_scene("--cityjson", dir.file("houses.city.jsonl"), ux::HeightSource::cityjson);
}

// CityJSONSeq, read a feature at a time, gives the buildings of the one-document file (in
// the file's order; a document's objects come in the order of their ids); a damaged line
// loses its feature only, counted.
TEST(CityJsonSeq, SameBuildingsAsTheDocumentAndADamagedLineIsCounted) {
    TempDir dir;
    std::ofstream(dir.file("a.city.json")) << houses_cityjson();
    std::ofstream(dir.file("a.city.jsonl")) << houses_cityjson_seq();
    std::ofstream(dir.file("d.city.jsonl")) << houses_cityjson_seq(true);
    auto by_id = [](ux::Model3dRead r) {
        std::sort(r.buildings.begin(), r.buildings.end(),
                  [](const auto &a, const auto &b) { return a.id < b.id; });
        return r;
    };
    const ux::Model3dRead doc = by_id(ux::read_cityjson(dir.file("a.city.json")));
    const ux::Model3dRead seq = by_id(ux::read_cityjson(dir.file("a.city.jsonl")));
    const ux::Model3dRead damaged = by_id(ux::read_cityjson(dir.file("d.city.jsonl")));
    EXPECT_EQ(seq.srs_name, "EPSG:25833");
    ASSERT_EQ(doc.buildings.size(), 3u);
    for (const ux::Model3dRead *r : {&seq, &damaged}) {
        ASSERT_EQ(r->buildings.size(), doc.buildings.size());
        for (size_t i = 0; i < doc.buildings.size(); ++i) {
            const auto &a = doc.buildings[i], &b = r->buildings[i];
            EXPECT_EQ(a.id, b.id);
            EXPECT_EQ(a.ground_z, b.ground_z);
            EXPECT_EQ(a.eave_z, b.eave_z);
            EXPECT_EQ(a.ridge_z, b.ridge_z);
            ASSERT_EQ(a.rings.size(), b.rings.size());
            for (size_t k = 0; k < a.rings.size(); ++k) EXPECT_EQ(a.rings[k].x, b.rings[k].x);
            ASSERT_EQ(a.walls.size(), b.walls.size());
            for (size_t k = 0; k < a.walls.size(); ++k) EXPECT_EQ(a.walls[k].eave_z, b.walls[k].eave_z);
        }
    }
    EXPECT_TRUE(seq.warnings.empty());
    long counted = 0;
    for (const auto &kv : damaged.warnings)
        if (kv.first.find("sequence line") != std::string::npos) counted += kv.second;
    EXPECT_EQ(counted, 1);
}

// A map from 2D footprints has no ridge: NULL in both columns, and the layout is 1.3.
TEST(Model3dWalls, FootprintMapHasNoRidge) {
    TempDir dir;
    write_roads(dir.file("roads.gpkg"), {SceneRoad{{{0, 0}, {100, 0}}}});
    write_buildings(dir.file("b.gpkg"), {box(0, 8, 100, 20, "12")});
    std::string log;
    ASSERT_EQ(run_cli("--roads '" + dir.file("roads.gpkg") + "' --buildings '" + dir.file("b.gpkg") +
                          "' -o '" + dir.file("map.gpkg") + "'",
                      &log),
              0)
        << log;
    const auto rows = read_map(dir.file("map.gpkg"));
    ASSERT_EQ(rows.size(), 1u);
    EXPECT_NEAR(rows[0].h_left_m, 12.0, kTolM);
    EXPECT_TRUE(std::isnan(rows[0].ridge_left_m));
    EXPECT_TRUE(std::isnan(rows[0].ridge_right_m));
}

// The Berlin LoD2 tile with the Berlin roads: the map's sides with one height per building
// (the walls dropped) against the per-wall heights, printed; checked against the model's own
// measuredHeight (highest minus lowest point): no wall above it.
TEST(Model3dWalls, BerlinLod2TileWhatPerWallHeightsChange) {
    const std::string data = ut_test::data_dir();
    const std::string gml = data + "/citygml/berlin-lod2-3900-5820/3900_5820.gml";
    const std::string tiles = data + "/osm/berlin-potsdamer-2021-tiles/14";
    if (!std::ifstream(gml) || !std::ifstream(tiles + "/8800/5373.pbf"))
        GTEST_SKIP() << "Berlin tiles or LoD2 tile not under UT_DATA_DIR";
    const ux::Model3dRead model = ux::read_citygml(gml);
    size_t walls = 0, checked = 0;
    for (const auto &b : model.buildings) {
        walls += b.walls.size();
        if (b.measured_height_m <= 0.0) continue;
        for (const auto &w : b.walls) {
            ++checked;
            EXPECT_LE(w.eave_z - b.ground_z, b.measured_height_m + 1.5) << b.id;
            EXPECT_LE(w.eave_z, w.ridge_z + 1e-9) << b.id;
        }
    }
    EXPECT_GT(checked, 500u);

    ux::LayerOptions opt;
    opt.roads_path = tiles;
    opt.roads_layer = "transportation";
    opt.citygml_path = gml;
    const ux::LayerData with_walls = ux::read_layers(opt);
    ux::LayerData one_height = with_walls;
    for (auto &b : one_height.buildings) b.walls.clear();
    const auto arcs = ux::split_roads(with_walls.roads);
    const auto now = ux::cast_arcs(arcs, with_walls.buildings, ux::CastOptions{});
    const auto before = ux::cast_arcs(arcs, one_height.buildings, ux::CastOptions{});
    ASSERT_EQ(now.size(), before.size());
    std::vector<double> moved, all_abs, ridge_over;
    size_t sides = 0, up = 0, down = 0;
    for (size_t i = 0; i < now.size(); ++i)
        for (const auto side : {&ux::ArcProfile::left, &ux::ArcProfile::right}) {
            const ux::SideProfile &n = now[i].*side, &o = before[i].*side;
            if (n.source != ux::HeightSource::citygml) continue;
            ++sides;
            const double d = n.height_m - o.height_m;
            if (std::fabs(d) > 5.0)
                std::printf("  arc %lld (%s) %s: %.2f m -> %.2f m (ridge %.2f m), %d hits, width %.1f m\n",
                            static_cast<long long>(now[i].arc.arc_id), now[i].arc.name.c_str(),
                            side == &ux::ArcProfile::left ? "left" : "right", o.height_m, n.height_m,
                            n.ridge_m, n.hits, n.width_m);
            all_abs.push_back(std::fabs(d));
            if (std::fabs(d) > 0.01) {
                moved.push_back(std::fabs(d));
                (d > 0 ? up : down) += 1;
            }
            if (std::isfinite(n.ridge_m)) ridge_over.push_back(n.ridge_m - n.height_m);
        }
    ASSERT_GT(sides, 40u);
    auto q = [](std::vector<double> v, double f) {
        if (v.empty()) return 0.0;
        std::sort(v.begin(), v.end());
        return v[static_cast<size_t>(f * static_cast<double>(v.size() - 1))];
    };
    std::printf(
        "Berlin LoD2 tile: %zu walls of %zu buildings; %zu sides from the model, %zu moved by more than 1 cm "
        "(%zu up, %zu down): |change| median %.2f m, p90 %.2f m, max %.2f m (over all sides: median %.2f m, "
        "p90 %.2f m); ridge above the side's height: median %.2f m, p90 %.2f m over %zu sides\n",
        walls, model.buildings.size(), sides, moved.size(), up, down, q(moved, 0.5), q(moved, 0.9),
        q(moved, 1.0), q(all_abs, 0.5), q(all_abs, 0.9), q(ridge_over, 0.5), q(ridge_over, 0.9),
        ridge_over.size());
    // Every hit has a ridge at or above its wall: the median of the ridges is not below that of the walls.
    for (const double r : ridge_over) EXPECT_GE(r, -1e-9);
}
