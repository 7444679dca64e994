// CityGML buildings (extract/src/citygml.cpp): hand-written LoD1/LoD2 files with known
// walls and roofs, then the real Berlin LoD2 tile against the model's own measuredHeight.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "citygml.hpp"
#include "cityjson.hpp"
#include "scene.hpp"
#include "urbantrench/extract/extract.hpp"
#include "urbantrench/extract/layers.hpp"
#include "common/data_dir.hpp"

namespace ux = ut::extract;
using namespace ut_test;

namespace {

struct Pt {
    double x, y, z;
};

std::string ring_xml(const std::vector<Pt> &pts) {
    std::ostringstream s;
    s.precision(12);
    s << "<gml:Polygon><gml:exterior><gml:LinearRing><gml:posList srsDimension=\"3\">";
    for (size_t i = 0; i <= pts.size(); ++i) {
        const Pt &p = pts[i % pts.size()];
        s << (i ? " " : "") << p.x << ' ' << p.y << ' ' << p.z;
    }
    s << "</gml:posList></gml:LinearRing></gml:exterior></gml:Polygon>";
    return s.str();
}

std::string surface(const char *kind, const std::vector<std::vector<Pt>> &polys) {
    std::string s =
        std::string("<bldg:boundedBy><bldg:") + kind + "><bldg:lod2MultiSurface><gml:MultiSurface>";
    for (const auto &p : polys) s += "<gml:surfaceMember>" + ring_xml(p) + "</gml:surfaceMember>";
    return s + "</gml:MultiSurface></bldg:lod2MultiSurface></bldg:" + kind + "></bldg:boundedBy>";
}

// A box's LoD2 surfaces from (x0, y0) to (x1, y1), ground at z0, walls to the eave at z1; a
// gable along x up to the ridge at z2 (z2 == z1: a flat roof).
std::string box_surfaces(double x0, double y0, double x1, double y1, double z0, double z1, double z2) {
    const double ym = 0.5 * (y0 + y1);
    std::string s = surface("GroundSurface", {{{x0, y0, z0}, {x0, y1, z0}, {x1, y1, z0}, {x1, y0, z0}}});
    if (z2 > z1) {
        s += surface("RoofSurface", {{{x0, y0, z1}, {x1, y0, z1}, {x1, ym, z2}, {x0, ym, z2}},
                                     {{x0, ym, z2}, {x1, ym, z2}, {x1, y1, z1}, {x0, y1, z1}}});
    } else {
        s += surface("RoofSurface", {{{x0, y0, z1}, {x1, y0, z1}, {x1, y1, z1}, {x0, y1, z1}}});
    }
    s += surface("WallSurface", {{{x0, y0, z0}, {x1, y0, z0}, {x1, y0, z1}, {x0, y0, z1}},
                                 {{x1, y0, z0}, {x1, y1, z0}, {x1, y1, z1}, {x1, y0, z1}},
                                 {{x1, y1, z0}, {x0, y1, z0}, {x0, y1, z1}, {x1, y1, z1}},
                                 {{x0, y1, z0}, {x0, y0, z0}, {x0, y0, z1}, {x0, y1, z1}}});
    return s;
}

std::string envelope(const std::string &srs) {
    if (srs.empty()) return "";
    return "<gml:boundedBy><gml:Envelope srsName=\"" + srs +
           "\" srsDimension=\"3\"><gml:lowerCorner>0 0 0</gml:lowerCorner><gml:upperCorner>1 1 "
           "1</gml:upperCorner>"
           "</gml:Envelope></gml:boundedBy>";
}

std::string city_model(const std::string &members) {
    return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
           "<CityModel xmlns=\"http://www.opengis.net/citygml/2.0\" xmlns:gml=\"http://www.opengis.net/gml\" "
           "xmlns:bldg=\"http://www.opengis.net/citygml/building/2.0\">" +
           members + "</CityModel>\n";
}

std::string member(const std::string &id, const std::string &srs, const std::string &body) {
    return "<cityObjectMember><bldg:Building gml:id=\"" + id + "\">" + envelope(srs) + body +
           "</bldg:Building></cityObjectMember>";
}

// EPSG:25833 coordinates of the scene's origin (kOriginX/Y are in 32633: same zone and datum
// realisation within centimetres, so the footprints land where the roads are).
constexpr double kX = kOriginX, kY = kOriginY;
const std::string kSrs = "urn:ogc:def:crs:EPSG::25833";

// Left of a road along y = 0 (x 0..100): a gabled house (eave 12 m, ridge 18 m above a ground at
// 34 m) with a flat-roofed part behind it (26 m); right: an LoD1 block 15 m high.
std::string street_model(const std::string &srs = kSrs) {
    const std::string house = box_surfaces(kX - 20, kY + 8, kX + 120, kY + 20, 34.0, 46.0, 52.0) +
                              "<bldg:measuredHeight>18</bldg:measuredHeight>" +
                              "<bldg:consistsOfBuildingPart><bldg:BuildingPart gml:id=\"part\">" +
                              box_surfaces(kX - 20, kY + 20, kX + 120, kY + 40, 34.0, 60.0, 60.0) +
                              "</bldg:BuildingPart></bldg:consistsOfBuildingPart>";
    std::string block = "<bldg:lod1Solid><gml:Solid><gml:exterior><gml:CompositeSurface>";
    const double x0 = kX - 20, x1 = kX + 120, y0 = kY - 40, y1 = kY - 11, z0 = 34, z1 = 49;
    for (const auto &p :
         std::vector<std::vector<Pt>>{{{x0, y0, z0}, {x0, y1, z0}, {x1, y1, z0}, {x1, y0, z0}},
                                      {{x0, y0, z1}, {x1, y0, z1}, {x1, y1, z1}, {x0, y1, z1}},
                                      {{x0, y0, z0}, {x1, y0, z0}, {x1, y0, z1}, {x0, y0, z1}},
                                      {{x1, y0, z0}, {x1, y1, z0}, {x1, y1, z1}, {x1, y0, z1}},
                                      {{x1, y1, z0}, {x0, y1, z0}, {x0, y1, z1}, {x1, y1, z1}},
                                      {{x0, y1, z0}, {x0, y0, z0}, {x0, y0, z1}, {x0, y1, z1}}})
        block += "<gml:surfaceMember>" + ring_xml(p) + "</gml:surfaceMember>";
    block += "</gml:CompositeSurface></gml:exterior></gml:Solid></bldg:lod1Solid>";
    return city_model(member("house", srs, house) + member("block", srs, block));
}

const ux::Model3dBuilding *find(const ux::Model3dRead &r, const std::string &id) {
    for (const auto &b : r.buildings)
        if (b.id == id) return &b;
    return nullptr;
}

double ring_area(const ux::Model3dFootprintRing &r) {
    double a = 0.0;
    for (size_t i = 0, j = r.x.size() - 1; i < r.x.size(); j = i++)
        a += (r.x[j] - r.x[i]) * (r.y[j] + r.y[i]);
    return 0.5 * std::fabs(a);
}

}  // namespace

TEST(CityGml, EaveRidgeGroundAndPartsOfHandWrittenBuildings) {
    TempDir dir;
    const std::string path = dir.file("street.gml");
    std::ofstream(path) << street_model();
    const ux::Model3dRead r = ux::read_citygml(path);
    EXPECT_EQ(r.srs_name, kSrs);
    ASSERT_EQ(r.buildings.size(), 3u);
    const auto *house = find(r, "house"), *part = find(r, "part"), *block = find(r, "block");
    ASSERT_TRUE(house && part && block);
    EXPECT_DOUBLE_EQ(house->ground_z, 34.0);
    EXPECT_DOUBLE_EQ(house->eave_z, 46.0);  // where the roof starts, not the ridge
    EXPECT_DOUBLE_EQ(house->ridge_z, 52.0);
    EXPECT_DOUBLE_EQ(house->measured_height_m, 18.0);
    EXPECT_TRUE(house->from_surfaces);
    EXPECT_FALSE(house->is_part);
    ASSERT_EQ(house->rings.size(), 1u);  // the ground surface
    EXPECT_NEAR(ring_area(house->rings[0]), 140.0 * 12.0, 1e-6);
    EXPECT_TRUE(part->is_part);
    EXPECT_DOUBLE_EQ(part->eave_z - part->ground_z, 26.0);
    EXPECT_FALSE(block->from_surfaces);  // LoD1: the solid's extent
    EXPECT_DOUBLE_EQ(block->eave_z - block->ground_z, 15.0);
    EXPECT_LT(block->measured_height_m, 0.0);
}

TEST(CityGml, StreetFromTheModelHasItsWallHeightsPerSide) {
    TempDir dir;
    std::ofstream(dir.file("street.gml")) << street_model();
    write_roads(dir.file("roads.gpkg"), {SceneRoad{{{0, 0}, {100, 0}}}});
    ux::LayerOptions opt;
    opt.roads_path = dir.file("roads.gpkg");
    opt.citygml_path = dir.file("street.gml");
    const ux::LayerData data = ux::read_layers(opt);
    EXPECT_EQ(data.buildings_driver, "CityGML");
    ASSERT_EQ(data.buildings.size(), 3u);
    std::vector<double> heights;
    for (const auto &b : data.buildings) {
        EXPECT_EQ(b.height_source, ux::HeightSource::citygml);
        heights.push_back(b.height_m);
    }
    std::sort(heights.begin(), heights.end());
    EXPECT_NEAR(heights[0], 12.0, 1e-9);
    EXPECT_NEAR(heights[1], 15.0, 1e-9);
    EXPECT_NEAR(heights[2], 26.0, 1e-9);
    const auto arcs = ux::split_roads(data.roads);
    ASSERT_EQ(arcs.size(), 1u);
    const auto prof = ux::cast_arcs(arcs, data.buildings, ux::CastOptions{});
    ASSERT_EQ(prof.size(), 1u);
    // Road digitised along +x: the house (y 8..20, eave 12 m) is on the left, the block on the right.
    EXPECT_NEAR(prof[0].left.width_m, 8.0, 1e-3);  // EPSG:25833 into 32633: sub-mm apart
    EXPECT_NEAR(prof[0].left.height_m, 12.0, 1e-9);
    EXPECT_EQ(prof[0].left.source, ux::HeightSource::citygml);
    EXPECT_NEAR(prof[0].right.width_m, 11.0, 1e-3);
    EXPECT_NEAR(prof[0].right.height_m, 15.0, 1e-9);
}

TEST(CityGml, MissingMixedAndBrokenInputAreClearErrors) {
    TempDir dir;
    write_roads(dir.file("roads.gpkg"), {SceneRoad{{{0, 0}, {100, 0}}}});
    ux::LayerOptions opt;
    opt.roads_path = dir.file("roads.gpkg");
    opt.citygml_path = dir.file("m.gml");
    auto message = [&]() -> std::string {
        try {
            (void)ux::read_layers(opt);
        } catch (const ux::Error &e) {
            return e.what();
        }
        return "";
    };
    std::ofstream(dir.file("m.gml")) << street_model("");  // no srsName anywhere
    EXPECT_NE(message().find("--model-srs"), std::string::npos);
    opt.model_srs = "EPSG:25833";
    EXPECT_EQ(message(), "");
    opt.model_srs.clear();
    {
        std::string mixed = street_model();
        const auto at = mixed.rfind(kSrs);
        mixed.replace(at, kSrs.size(), "urn:ogc:def:crs:EPSG::25832");
        std::ofstream(dir.file("m.gml")) << mixed;
    }
    EXPECT_NE(message().find("mixes coordinate reference systems"), std::string::npos);
    {
        const std::string whole = street_model();
        std::ofstream(dir.file("m.gml")) << whole.substr(0, whole.size() / 3);  // cut mid-element
    }
    const std::string cut = message();
    EXPECT_FALSE(cut.empty());
    std::ofstream(dir.file("m.gml")) << "not xml at all";
    EXPECT_FALSE(message().empty());
    opt.citygml_path = dir.file("missing.gml");
    EXPECT_FALSE(message().empty());
}

// The real tile: each building's ridge above its ground against the model's own
// measuredHeight (highest minus lowest point, CityGML 2.0 8.2), and the eave never above it.
TEST(CityGml, BerlinLod2TileHeightsAgreeWithTheModelsMeasuredHeight) {
    const std::string data = ut_test::data_dir();
    const std::string path = data + "/citygml/berlin-lod2-3900-5820/3900_5820.gml";
    if (!std::ifstream(path)) GTEST_SKIP() << "no " << path << " (set UT_DATA_DIR)";
    const ux::Model3dRead r = ux::read_citygml(path);
    EXPECT_EQ(r.srs_name, "urn:ogc:def:crs:EPSG::25833");
    ASSERT_EQ(r.buildings.size(), 75u);
    std::vector<double> diff;
    for (const auto &b : r.buildings) {
        EXPECT_LE(b.eave_z, b.ridge_z + 1e-9) << b.id;
        EXPECT_GT(b.eave_z, b.ground_z) << b.id;
        if (b.measured_height_m > 0.0)
            diff.push_back(std::fabs(b.ridge_z - b.ground_z - b.measured_height_m));
    }
    ASSERT_GE(diff.size(), 70u);
    std::sort(diff.begin(), diff.end());
    const double median = diff[diff.size() / 2], p90 = diff[diff.size() * 9 / 10];
    std::printf(
        "ridge - ground vs measuredHeight over %zu buildings: median %.3f m, p90 %.3f m, max %.3f m\n",
        diff.size(), median, p90, diff.back());
    EXPECT_LT(median, 0.5);
    EXPECT_LT(p90, 2.0);
}

// The same streets from the OpenStreetMap vector tiles and from the LoD2 tile: the map from
// footprints against the map from a 3D model. The facades are the same walls: widths agree to
// about a metre on most sides; heights differ more (OSM heights are storeys x 3.66 or tags).
TEST(CityGml, BerlinStreetsFromOsmAndFromTheLod2ModelShareTheirFacades) {
    const std::string data = ut_test::data_dir();
    const std::string gml = data + "/citygml/berlin-lod2-3900-5820/3900_5820.gml";
    const std::string tiles = data + "/osm/berlin-potsdamer-2021-tiles/14";
    if (!std::ifstream(gml) || !std::ifstream(tiles + "/8800/5373.pbf"))
        GTEST_SKIP() << "Berlin tiles or LoD2 tile not under UT_DATA_DIR";
    ux::LayerOptions osm;
    osm.roads_path = osm.buildings_path = tiles;
    osm.roads_layer = "transportation";
    osm.buildings_layer = "building";
    osm.height_field = "render_height";
    ux::LayerOptions lod2 = osm;
    lod2.buildings_path.clear();
    lod2.buildings_layer.clear();
    lod2.citygml_path = gml;
    const ux::LayerData a = ux::read_layers(osm), b = ux::read_layers(lod2);
    const auto arcs = ux::split_roads(a.roads);
    ASSERT_EQ(arcs.size(), ux::split_roads(b.roads).size());
    const auto pa = ux::cast_arcs(arcs, a.buildings, ux::CastOptions{});
    const auto pb = ux::cast_arcs(arcs, b.buildings, ux::CastOptions{});
    std::vector<double> dw, dh;
    for (size_t i = 0; i < pa.size(); ++i) {
        for (const auto side : {&ux::ArcProfile::left, &ux::ArcProfile::right}) {
            const ux::SideProfile &o = pa[i].*side, &m = pb[i].*side;
            if (m.source != ux::HeightSource::citygml || m.coverage < 0.5 || o.coverage < 0.5) continue;
            dw.push_back(std::fabs(o.width_m - m.width_m));
            dh.push_back(o.height_m - m.height_m);
        }
    }
    ASSERT_GE(dw.size(), 40u) << "too few sides covered by both";
    std::vector<double> adh;
    for (double d : dh) adh.push_back(std::fabs(d));
    std::sort(dw.begin(), dw.end());
    std::sort(dh.begin(), dh.end());
    std::sort(adh.begin(), adh.end());
    const auto at = [](const std::vector<double> &v, double q) {
        return v[static_cast<size_t>(q * static_cast<double>(v.size() - 1))];
    };
    std::printf(
        "%zu sides: |width OSM - LoD2| median %.2f m, p90 %.2f m; height OSM - LoD2 median %.2f m, "
        "|.| median %.2f m, p90 %.2f m\n",
        dw.size(), at(dw, 0.5), at(dw, 0.9), at(dh, 0.5), at(adh, 0.5), at(adh, 0.9));
    EXPECT_LT(at(dw, 0.5), 1.0);  // the same walls
}

namespace {

// The street of street_model() as CityJSON 2.0 (millimetre integer vertices): the house an
// LoD2.2 Solid with semantic surfaces (and an LoD1.2 alternative that must not be used), its
// part a BuildingPart child, the block an LoD1.2 Solid without semantics.
std::string street_cityjson(const std::string &reference = "https://www.opengis.net/def/crs/EPSG/0/25833",
                            const std::string &bad_index = "") {
    std::vector<Pt> verts;
    auto v = [&](double x, double y, double z) {
        verts.push_back({x, y, z});
        return verts.size() - 1;
    };
    // A box's surfaces as index rings: ground, roof(s), 4 walls; gable along x when z2 > z1.
    auto box = [&](double x0, double y0, double x1, double y1, double z0, double z1, double z2,
                   bool semantic) {
        const double ym = 0.5 * (y0 + y1);
        std::vector<std::pair<std::string, std::vector<size_t>>> f;
        f.push_back({"GroundSurface", {v(x0, y0, z0), v(x0, y1, z0), v(x1, y1, z0), v(x1, y0, z0)}});
        if (z2 > z1) {
            f.push_back({"RoofSurface", {v(x0, y0, z1), v(x1, y0, z1), v(x1, ym, z2), v(x0, ym, z2)}});
            f.push_back({"RoofSurface", {v(x0, ym, z2), v(x1, ym, z2), v(x1, y1, z1), v(x0, y1, z1)}});
        } else {
            f.push_back({"RoofSurface", {v(x0, y0, z1), v(x1, y0, z1), v(x1, y1, z1), v(x0, y1, z1)}});
        }
        f.push_back({"WallSurface", {v(x0, y0, z0), v(x1, y0, z0), v(x1, y0, z1), v(x0, y0, z1)}});
        f.push_back({"WallSurface", {v(x1, y0, z0), v(x1, y1, z0), v(x1, y1, z1), v(x1, y0, z1)}});
        f.push_back({"WallSurface", {v(x1, y1, z0), v(x0, y1, z0), v(x0, y1, z1), v(x1, y1, z1)}});
        f.push_back({"WallSurface", {v(x0, y1, z0), v(x0, y0, z0), v(x0, y0, z1), v(x0, y1, z1)}});
        std::ostringstream b, sem;
        b << "[[";
        sem << "[[";
        for (size_t i = 0; i < f.size(); ++i) {
            b << (i ? "," : "") << "[[";
            for (size_t k = 0; k < f[i].second.size(); ++k) b << (k ? "," : "") << f[i].second[k];
            b << "]]";
            const int type = f[i].first == "GroundSurface" ? 0 : f[i].first == "RoofSurface" ? 1 : 2;
            sem << (i ? "," : "") << type;
        }
        b << "]]";
        sem << "]]";
        std::string g = R"({"type":"Solid","lod":")" + std::string(semantic ? "2.2" : "1.2") +
                        R"(","boundaries":)" + b.str();
        if (semantic)
            g +=
                R"(,"semantics":{"surfaces":[{"type":"GroundSurface"},{"type":"RoofSurface"},{"type":"WallSurface"}],"values":)" +
                sem.str() + "}";
        return g + "}";
    };
    const std::string house = box(-20, 8, 120, 20, 34, 46, 52, true);
    const std::string house_lod1 = box(-20, 8, 120, 20, 34, 70, 70, false);  // wrong on purpose
    const std::string part = box(-20, 20, 120, 40, 34, 60, 60, true);
    const std::string block = box(-20, -40, 120, -11, 34, 49, 49, false);
    std::ostringstream j;
    j << R"({"type":"CityJSON","version":"2.0","transform":{"scale":[0.001,0.001,0.001],"translate":[)" << kX
      << ',' << kY << R"(,0]},"metadata":{"referenceSystem":")" << reference << R"("},"CityObjects":{)"
      << R"("house":{"type":"Building","attributes":{"measuredHeight":18},"children":["part"],"geometry":[)"
      << house_lod1 << ',' << house << "]},"
      << R"("part":{"type":"BuildingPart","parents":["house"],"geometry":[)" << part << "]},"
      << R"("block":{"type":"Building","geometry":[)" << block << "]}" << (bad_index.empty() ? "" : ",")
      << (bad_index.empty()
              ? ""
              : R"("broken":{"type":"Building","geometry":[{"type":"MultiSurface","lod":"2","boundaries":[[[0,1,)" +
                    bad_index + "]]]}]}")
      << R"(},"vertices":[)";
    for (size_t i = 0; i < verts.size(); ++i)
        j << (i ? "," : "") << '[' << std::llround(verts[i].x * 1000) << ','
          << std::llround(verts[i].y * 1000) << ',' << std::llround(verts[i].z * 1000) << ']';
    j << "]}";
    return j.str();
}

}  // namespace

TEST(CityJson, SameStreetAsTheCityGmlFileSameBuildings) {
    TempDir dir;
    std::ofstream(dir.file("street.json")) << street_cityjson();
    const ux::Model3dRead r = ux::read_cityjson(dir.file("street.json"));
    EXPECT_EQ(r.srs_name, "EPSG:25833");
    ASSERT_EQ(r.buildings.size(), 3u);
    const auto *house = find(r, "house"), *part = find(r, "part"), *block = find(r, "block");
    ASSERT_TRUE(house && part && block);
    EXPECT_NEAR(house->eave_z - house->ground_z, 12.0, 1e-9);  // LoD2.2 chosen over the LoD1.2 box
    EXPECT_NEAR(house->ridge_z - house->ground_z, 18.0, 1e-9);
    EXPECT_DOUBLE_EQ(house->measured_height_m, 18.0);
    EXPECT_TRUE(part->is_part);
    EXPECT_NEAR(part->eave_z - part->ground_z, 26.0, 1e-9);
    EXPECT_FALSE(block->from_surfaces);
    EXPECT_NEAR(block->eave_z - block->ground_z, 15.0, 1e-9);
    ASSERT_EQ(house->rings.size(), 1u);
    EXPECT_NEAR(ring_area(house->rings[0]), 140.0 * 12.0, 1e-3);

    // Through the extractor: the same per-side heights as from CityGML, source cityjson.
    std::ofstream(dir.file("street.gml")) << street_model();
    write_roads(dir.file("roads.gpkg"), {SceneRoad{{{0, 0}, {100, 0}}}});
    ux::LayerOptions opt;
    opt.roads_path = dir.file("roads.gpkg");
    opt.cityjson_path = dir.file("street.json");
    const ux::LayerData from_json = ux::read_layers(opt);
    opt.cityjson_path.clear();
    opt.citygml_path = dir.file("street.gml");
    const ux::LayerData from_gml = ux::read_layers(opt);
    EXPECT_EQ(from_json.buildings_driver, "CityJSON");
    const auto arcs = ux::split_roads(from_json.roads);
    const auto pj = ux::cast_arcs(arcs, from_json.buildings, ux::CastOptions{});
    const auto pg = ux::cast_arcs(arcs, from_gml.buildings, ux::CastOptions{});
    ASSERT_EQ(pj.size(), 1u);
    EXPECT_EQ(pj[0].left.source, ux::HeightSource::cityjson);
    EXPECT_NEAR(pj[0].left.height_m, pg[0].left.height_m, 1e-9);
    EXPECT_NEAR(pj[0].right.height_m, pg[0].right.height_m, 1e-9);
    EXPECT_NEAR(pj[0].left.width_m, pg[0].left.width_m, 1e-3);  // millimetre vertices
}

TEST(CityJson, BadInputIsCountedOrAClearError) {
    TempDir dir;
    // A vertex index out of range: that object's ring is counted and skipped, the rest read.
    std::ofstream(dir.file("bad_index.json"))
        << street_cityjson("https://www.opengis.net/def/crs/EPSG/0/25833", "999999");
    const ux::Model3dRead r = ux::read_cityjson(dir.file("bad_index.json"));
    EXPECT_EQ(r.buildings.size(), 3u);
    long counted = 0;
    for (const auto &kv : r.warnings)
        if (kv.first.find("bad vertex index") != std::string::npos) counted += kv.second;
    EXPECT_EQ(counted, 1);
    // 1.0-style URN and a compound CRS name are read as EPSG codes.
    std::ofstream(dir.file("urn.json")) << street_cityjson("urn:ogc:def:crs:EPSG::7415");
    EXPECT_EQ(ux::read_cityjson(dir.file("urn.json")).srs_name, "EPSG:7415");
    auto error_of = [&](const std::string &text) -> std::string {
        std::ofstream(dir.file("e.json")) << text;
        try {
            (void)ux::read_cityjson(dir.file("e.json"));
        } catch (const ux::Error &e) {
            return e.what();
        }
        return "";
    };
    const std::string whole = street_cityjson();
    EXPECT_NE(error_of(whole.substr(0, whole.size() / 2)).find("not JSON"), std::string::npos);
    EXPECT_NE(error_of(R"({"type":"FeatureCollection","features":[]})").find("not CityJSON"),
              std::string::npos);
    EXPECT_NE(error_of(R"({"type":"CityJSON","version":"2.0","CityObjects":{}})").find("vertices"),
              std::string::npos);
    EXPECT_NE(
        error_of(
            R"({"type":"CityJSON","version":"2.0","transform":{"scale":"x"},"vertices":[],"CityObjects":{}})")
            .find("transform"),
        std::string::npos);
    // Types that are not what the format says are skipped, not a crash.
    EXPECT_EQ(
        error_of(
            R"({"type":"CityJSON","version":"2.0","vertices":[[0,0,0]],"CityObjects":{"a":{"type":"Building","geometry":[{"type":"Solid","lod":2,"boundaries":"no"}]},"b":7}})"),
        "");
}

namespace {

// Every figure of the buildings read, for equality across ways of reading one file.
std::string describe(const ux::Model3dRead &r) {
    std::ostringstream s;
    s.precision(17);
    s << r.srs_name << '\n';
    for (const auto &b : r.buildings) {
        s << b.id << ' ' << b.is_part << ' ' << b.ground_z << ' ' << b.eave_z << ' ' << b.ridge_z << ' '
          << b.measured_height_m << ' ' << b.from_surfaces << " rings";
        for (const auto &ring : b.rings)
            for (size_t i = 0; i < ring.x.size(); ++i) s << ' ' << ring.x[i] << ',' << ring.y[i];
        s << " walls";
        for (const auto &w : b.walls)
            s << ' ' << w.x0 << ',' << w.y0 << ',' << w.x1 << ',' << w.y1 << ':' << w.eave_z << '/'
              << w.ridge_z;
        s << '\n';
    }
    for (const auto &kv : r.warnings) s << kv.first << '=' << kv.second << '\n';
    return s.str();
}

}  // namespace

// The streamed reader (libxml2 batches of members, each parsed by libcitygml) gives what
// libcitygml gives of the whole file, whatever the batch size.
TEST(CityGml, BatchesOfAnySizeGiveTheBuildingsOfTheWholeFile) {
    TempDir dir;
    std::ofstream(dir.file("street.gml")) << street_model();
    const std::string whole = describe(ux::read_citygml(dir.file("street.gml"), 0));
    EXPECT_NE(whole.find("house"), std::string::npos);
    for (const size_t batch : {size_t{1}, size_t{2}, size_t{256}})
        EXPECT_EQ(describe(ux::read_citygml(dir.file("street.gml"), batch)), whole) << "batch " << batch;

    const std::string path = ut_test::data_dir() + "/citygml/berlin-lod2-3900-5820/3900_5820.gml";
    if (!std::ifstream(path)) GTEST_SKIP() << "no " << path << " (set UT_DATA_DIR)";
    const std::string berlin = describe(ux::read_citygml(path, 0));
    EXPECT_GT(berlin.size(), 10000u);
    for (const size_t batch : {size_t{1}, size_t{7}, size_t{256}})
        EXPECT_EQ(describe(ux::read_citygml(path, batch)), berlin) << "batch " << batch;
}

// The map from the Berlin tile: the same arcs, byte for byte in every field, whatever the
// batch size and the thread count.
TEST(CityGml, BerlinMapDoesNotDependOnBatchSizeOrThreads) {
    const std::string data = ut_test::data_dir();
    const std::string gml = data + "/citygml/berlin-lod2-3900-5820/3900_5820.gml";
    const std::string tiles = data + "/osm/berlin-potsdamer-2021-tiles/14";
    if (!std::ifstream(gml) || !std::ifstream(tiles + "/8800/5373.pbf"))
        GTEST_SKIP() << "Berlin tiles or LoD2 tile not under UT_DATA_DIR";
    TempDir dir;
    std::vector<std::vector<ArcRow>> maps;
    for (const char *how : {"--citygml-batch 0 --threads 1", "--citygml-batch 1 --threads 2",
                            "--citygml-batch 9 --threads 1", "--threads 2"}) {
        std::string log;
        const std::string out = dir.file("m.gpkg");
        ASSERT_EQ(run_cli("--roads '" + tiles + ":transportation' --citygml '" + gml + "' -q -o '" + out +
                              "' " + how,
                          &log),
                  0)
            << how << ": " << log;
        maps.push_back(read_arcs(out));
    }
    ASSERT_GT(maps[0].size(), 100u);
    for (size_t m = 1; m < maps.size(); ++m) {
        ASSERT_EQ(maps[m].size(), maps[0].size());
        for (size_t i = 0; i < maps[0].size(); ++i)
            EXPECT_EQ(maps[m][i].all_fields, maps[0][i].all_fields) << m;
    }
}
