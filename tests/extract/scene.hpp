// Hand-built extraction scenes for the tests: roads and buildings written with GDAL into
// a temporary folder, and the trench map read back with GDAL (not with extractor code).
//
// Scenes are drawn in UTM 33N (EPSG:32633) around a local origin at x = 500000 m,
// y = 5800000 m, which is the zone the extractor picks for them, so the coordinates in
// the tests are the metric coordinates the extractor works in, and the answers
// (facade distances, heights) can be written out by hand.
#pragma once

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

#include <gdal_priv.h>
#include <ogrsf_frmts.h>

#include "common/temp_dir.hpp"

namespace ut_test {

constexpr double kOriginX = 500000.0;
constexpr double kOriginY = 5800000.0;

struct P {
    double x, y;
};

struct SceneRoad {
    std::vector<P> pts;
    std::string highway = "residential";
    std::string name = "Test street";
    long long id = 1;
};

struct SceneBuilding {
    std::vector<P> ring;  // open or closed; local coordinates
    std::string height;   // empty = not set
    std::string levels;   // empty = not set
};

inline SceneBuilding box(double x0, double y0, double x1, double y1, const std::string &height = "",
                         const std::string &levels = "") {
    return SceneBuilding{{{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}, height, levels};
}

// TempDir: tests/common/temp_dir.hpp.

inline GDALDataset *create_vector(const std::string &path, const char *driver) {
    GDALAllRegister();
    GDALDriver *drv = GetGDALDriverManager()->GetDriverByName(driver);
    if (!drv) return nullptr;
    return drv->Create(path.c_str(), 0, 0, 0, GDT_Unknown, nullptr);
}

// Writes roads as a line layer "roads" (fields highway, name, osm_id); epsg 0 = no CRS.
inline void write_roads(const std::string &path, const std::vector<SceneRoad> &roads,
                        const char *driver = "GPKG", int epsg = 32633) {
    GDALDataset *ds = create_vector(path, driver);
    if (!ds) throw std::runtime_error("cannot create test file " + path);
    OGRSpatialReference srs;
    srs.importFromEPSG(epsg ? epsg : 4326);
    srs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    OGRLayer *l = ds->CreateLayer("roads", epsg ? &srs : nullptr, wkbLineString, nullptr);
    OGRFieldDefn hw("highway", OFTString), nm("name", OFTString), id("osm_id", OFTInteger64);
    l->CreateField(&hw);
    l->CreateField(&nm);
    l->CreateField(&id);
    for (const auto &r : roads) {
        OGRFeature f(l->GetLayerDefn());
        f.SetField("highway", r.highway.c_str());
        f.SetField("name", r.name.c_str());
        f.SetField("osm_id", static_cast<GIntBig>(r.id));
        OGRLineString ls;
        for (const P &p : r.pts) ls.addPoint(kOriginX + p.x, kOriginY + p.y);
        f.SetGeometry(&ls);
        if (l->CreateFeature(&f) != OGRERR_NONE)
            throw std::runtime_error("cannot write a test feature to " + path);
    }
    GDALClose(ds);
}

// Writes buildings as a polygon layer "buildings" (fields height, building:levels as text).
inline void write_buildings(const std::string &path, const std::vector<SceneBuilding> &buildings,
                            const char *driver = "GPKG", int epsg = 32633) {
    GDALDataset *ds = create_vector(path, driver);
    if (!ds) throw std::runtime_error("cannot create test file " + path);
    OGRSpatialReference srs;
    srs.importFromEPSG(epsg ? epsg : 4326);
    srs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    OGRLayer *l = ds->CreateLayer("buildings", epsg ? &srs : nullptr, wkbPolygon, nullptr);
    OGRFieldDefn h("height", OFTString), lv("building:levels", OFTString);
    l->CreateField(&h);
    l->CreateField(&lv);
    for (const auto &b : buildings) {
        OGRFeature f(l->GetLayerDefn());
        if (!b.height.empty()) f.SetField("height", b.height.c_str());
        if (!b.levels.empty()) f.SetField("building:levels", b.levels.c_str());
        OGRPolygon poly;
        auto *ring = new OGRLinearRing();
        for (const P &p : b.ring) ring->addPoint(kOriginX + p.x, kOriginY + p.y);
        ring->closeRings();
        poly.addRingDirectly(ring);
        f.SetGeometry(&poly);
        if (l->CreateFeature(&f) != OGRERR_NONE)
            throw std::runtime_error("cannot write a test feature to " + path);
    }
    GDALClose(ds);
}

// One row of ut_arcs as read back by GDAL.
struct ArcRow {
    long long arc_id = 0, source_id = 0;
    std::string name, road_class;
    double length_m = 0, w_left_m = 0, w_right_m = 0, h_left_m = 0, h_right_m = 0;
    double coverage_left = 0, coverage_right = 0;
    long long stations = 0, stations_left = 0, stations_right = 0, stations_inside = 0;
    std::string h_left_source, h_right_source;
    std::string wkt;
    std::string all_fields;  // every field and the geometry, for equality checks
};

inline std::vector<ArcRow> read_arcs(const std::string &path) {
    std::vector<ArcRow> rows;
    GDALAllRegister();
    GDALDataset *ds = static_cast<GDALDataset *>(
        GDALOpenEx(path.c_str(), GDAL_OF_VECTOR | GDAL_OF_READONLY, nullptr, nullptr, nullptr));
    if (!ds) return rows;
    OGRLayer *l = ds->GetLayerByName("ut_arcs");
    if (!l) {
        GDALClose(ds);
        return rows;
    }
    for (auto &f : *l) {
        ArcRow r;
        r.arc_id = f->GetFieldAsInteger64("arc_id");
        r.source_id = f->GetFieldAsInteger64("source_id");
        r.name = f->GetFieldAsString("name");
        r.road_class = f->GetFieldAsString("road_class");
        r.length_m = f->GetFieldAsDouble("length_m");
        r.w_left_m = f->GetFieldAsDouble("w_left_m");
        r.w_right_m = f->GetFieldAsDouble("w_right_m");
        r.h_left_m = f->GetFieldAsDouble("h_left_m");
        r.h_right_m = f->GetFieldAsDouble("h_right_m");
        r.coverage_left = f->GetFieldAsDouble("coverage_left");
        r.coverage_right = f->GetFieldAsDouble("coverage_right");
        r.stations = f->GetFieldAsInteger64("stations");
        r.stations_left = f->GetFieldAsInteger64("stations_left");
        r.stations_right = f->GetFieldAsInteger64("stations_right");
        r.stations_inside = f->GetFieldAsInteger64("stations_inside");
        r.h_left_source = f->GetFieldAsString("h_left_source");
        r.h_right_source = f->GetFieldAsString("h_right_source");
        if (const OGRGeometry *g = f->GetGeometryRef()) r.wkt = g->exportToWkt();
        std::ostringstream all;
        all.precision(17);
        for (int i = 0; i < f->GetFieldCount(); ++i)
            all << f->GetFieldDefnRef(i)->GetNameRef() << "=" << f->GetFieldAsString(i) << ";";
        all << r.wkt;
        r.all_fields = all.str();
        rows.push_back(r);
    }
    GDALClose(ds);
    return rows;
}

inline std::string file_bytes(const std::string &path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

inline bool exists(const std::string &path) {
    struct stat st;
    return ::stat(path.c_str(), &st) == 0;
}

// Runs one of the extract/ tools; returns its exit status (-1 if it did not exit), its
// stderr+stdout in output.
inline int run_tool(const char *exe, const std::string &args, std::string *output = nullptr) {
    const std::string log = std::string("/tmp/ut_extract_cli_") + std::to_string(::getpid()) + ".log";
    const std::string cmd = std::string("'") + exe + "' " + args + " >'" + log + "' 2>&1";
    const int rc = std::system(cmd.c_str());
    if (output) *output = file_bytes(log);
    std::remove(log.c_str());
    if (rc == -1 || !WIFEXITED(rc)) return -1;
    return WEXITSTATUS(rc);
}

// Runs utrench-extract.
inline int run_cli(const std::string &args, std::string *output = nullptr) {
    return run_tool(UT_EXTRACT_EXE, args, output);
}

}  // namespace ut_test
