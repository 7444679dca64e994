// Writes small GeoPackage trench maps for the tests with plain SQLite: the GeoPackage
// core tables, the project tables from schema/trench_map.sql (read from the source tree
// at run time) and geometry blobs encoded here, independently of the SDK's parser.
#pragma once

#include <sqlite3.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace ut_test {

struct LonLatDeg {
    double lon_deg;
    double lat_deg;
};

enum class Envelope { kNone = 0, kXY = 1, kXYZ = 2, kXYM = 3, kXYZM = 4 };
enum class Dims { kXY, kXYZ, kXYM, kXYZM };

struct BlobOptions {
    bool big_endian_header = false;
    bool big_endian_wkb = false;
    Envelope envelope = Envelope::kXY;
    Dims dims = Dims::kXY;
    bool ewkb_type = false;  // PostGIS-style high-bit Z/M flags instead of ISO 1000s
    int32_t srs_id = 4326;
};

class BlobWriter {
  public:
    void u8(uint8_t v) { bytes.push_back(v); }
    void u32(uint32_t v, bool big_endian) {
        for (int i = 0; i < 4; ++i) {
            const int shift = big_endian ? 8 * (3 - i) : 8 * i;
            bytes.push_back(static_cast<uint8_t>((v >> shift) & 0xFFu));
        }
    }
    void f64(double v, bool big_endian) {
        uint64_t raw;
        std::memcpy(&raw, &v, sizeof raw);
        for (int i = 0; i < 8; ++i) {
            const int shift = big_endian ? 8 * (7 - i) : 8 * i;
            bytes.push_back(static_cast<uint8_t>((raw >> shift) & 0xFFu));
        }
    }
    std::vector<uint8_t> bytes;
};

inline std::vector<uint8_t> linestring_blob(const std::vector<LonLatDeg> &points, const BlobOptions &o = {}) {
    BlobWriter w;
    w.u8('G');
    w.u8('P');
    w.u8(0);  // GeoPackage binary version 1
    const uint8_t flags =
        static_cast<uint8_t>((static_cast<unsigned>(o.envelope) << 1) | (o.big_endian_header ? 0u : 1u));
    w.u8(flags);
    w.u32(static_cast<uint32_t>(o.srs_id), o.big_endian_header);
    double min_x = 1e300, max_x = -1e300, min_y = 1e300, max_y = -1e300;
    for (const LonLatDeg &p : points) {
        min_x = std::min(min_x, p.lon_deg);
        max_x = std::max(max_x, p.lon_deg);
        min_y = std::min(min_y, p.lat_deg);
        max_y = std::max(max_y, p.lat_deg);
    }
    if (o.envelope != Envelope::kNone) {
        for (double v : {min_x, max_x, min_y, max_y}) w.f64(v, o.big_endian_header);
        if (o.envelope == Envelope::kXYZ || o.envelope == Envelope::kXYZM) {
            w.f64(0.0, o.big_endian_header);
            w.f64(5.0, o.big_endian_header);
        }
        if (o.envelope == Envelope::kXYM || o.envelope == Envelope::kXYZM) {
            w.f64(0.0, o.big_endian_header);
            w.f64(9.0, o.big_endian_header);
        }
    }
    const bool z = o.dims == Dims::kXYZ || o.dims == Dims::kXYZM;
    const bool m = o.dims == Dims::kXYM || o.dims == Dims::kXYZM;
    w.u8(o.big_endian_wkb ? 0 : 1);
    uint32_t type = 2;
    if (o.ewkb_type) {
        type |= (z ? 0x80000000u : 0u) | (m ? 0x40000000u : 0u);
    } else {
        type += (z && m) ? 3000u : z ? 1000u : m ? 2000u : 0u;
    }
    w.u32(type, o.big_endian_wkb);
    w.u32(static_cast<uint32_t>(points.size()), o.big_endian_wkb);
    for (size_t i = 0; i < points.size(); ++i) {
        w.f64(points[i].lon_deg, o.big_endian_wkb);
        w.f64(points[i].lat_deg, o.big_endian_wkb);
        if (z) w.f64(12.5 + static_cast<double>(i), o.big_endian_wkb);
        if (m) w.f64(100.0 * static_cast<double>(i), o.big_endian_wkb);
    }
    return w.bytes;
}

struct TestArc {
    int64_t arc_id = 0;
    int64_t source_id = 0;
    std::vector<LonLatDeg> points;
    double w_left_m = 8.0, w_right_m = 9.0, h_left_m = 20.0, h_right_m = 18.0;
    double coverage_left = 0.9, coverage_right = 0.8;
    double w_left_spread_m = 0.5, w_right_spread_m = 0.6, h_left_spread_m = 1.5, h_right_spread_m = 2.5;
    std::vector<uint8_t> blob;  // when not empty, written instead of encoding points
};

struct MapOptions {
    bool gpkg_application_id = true;
    bool gpkg_core_tables = true;
    bool project_tables = true;
    std::string layout_major = "1";
    std::string layout_minor = "0";
    BlobOptions blob;
    std::vector<std::string> extra_sql;  // run after the arcs are written (to break things)
    // The GeoPackage R-tree of ut_arcs.geom (rtree_ut_arcs_geom, as GDAL's CreateSpatialIndex
    // names it), filled from each arc's points (an arc given only as a blob gets no entry).
    bool rtree = false;
};

inline std::string read_text_file(const std::string &path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

inline std::string schema_sql() {
    return read_text_file(std::string(UT_SOURCE_DIR) + "/schema/trench_map.sql");
}

// Returns an empty string on success, else what failed.
inline std::string write_test_map(const std::string &path, const std::vector<TestArc> &arcs,
                                  const MapOptions &o = {}) {
    std::remove(path.c_str());
    sqlite3 *db = nullptr;
    if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) !=
        SQLITE_OK) {
        sqlite3_close(db);
        return "cannot create " + path;
    }
    auto exec = [db](const std::string &sql) -> std::string {
        char *err = nullptr;
        if (sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
            std::string msg = std::string(err ? err : "?") + " in: " + sql.substr(0, 200);
            sqlite3_free(err);
            return msg;
        }
        return {};
    };
    std::string err;
    auto run = [&](const std::string &sql) {
        if (err.empty()) err = exec(sql);
    };
    run("BEGIN");
    if (o.gpkg_application_id) run("PRAGMA application_id = 1196444487; PRAGMA user_version = 10300");
    if (o.gpkg_core_tables) {
        run("CREATE TABLE gpkg_spatial_ref_sys (srs_name TEXT NOT NULL, srs_id INTEGER PRIMARY KEY, "
            "organization TEXT NOT NULL, organization_coordsys_id INTEGER NOT NULL, definition TEXT NOT "
            "NULL, "
            "description TEXT)");
        run("INSERT INTO gpkg_spatial_ref_sys VALUES ('WGS 84 geodetic', 4326, 'EPSG', 4326, 'GEOGCS[\"WGS "
            "84\"]', "
            "'longitude/latitude on the WGS 84 ellipsoid'), ('Undefined cartesian SRS', -1, 'NONE', -1, "
            "'undefined', NULL), ('Undefined geographic SRS', 0, 'NONE', 0, 'undefined', NULL)");
        run("CREATE TABLE gpkg_contents (table_name TEXT NOT NULL PRIMARY KEY, data_type TEXT NOT NULL, "
            "identifier TEXT UNIQUE, description TEXT DEFAULT '', last_change DATETIME NOT NULL DEFAULT "
            "(strftime('%Y-%m-%dT%H:%M:%fZ','now')), min_x DOUBLE, min_y DOUBLE, max_x DOUBLE, max_y DOUBLE, "
            "srs_id INTEGER REFERENCES gpkg_spatial_ref_sys(srs_id))");
        run("CREATE TABLE gpkg_geometry_columns (table_name TEXT NOT NULL, column_name TEXT NOT NULL, "
            "geometry_type_name TEXT NOT NULL, srs_id INTEGER NOT NULL, z TINYINT NOT NULL, m TINYINT NOT "
            "NULL, "
            "PRIMARY KEY (table_name, column_name))");
    }
    if (o.project_tables) {
        run(schema_sql());
        if (o.gpkg_core_tables) {
            run("INSERT INTO gpkg_contents (table_name, data_type, identifier, srs_id) VALUES "
                "('ut_arcs', 'features', 'ut_arcs', 4326), ('ut_metadata', 'attributes', 'ut_metadata', 0), "
                "('ut_inputs', 'attributes', 'ut_inputs', 0)");
            run("INSERT INTO gpkg_geometry_columns VALUES ('ut_arcs', 'geom', 'LINESTRING', 4326, 0, 0)");
        }
        if (!o.layout_major.empty())
            run("INSERT INTO ut_metadata VALUES ('layout_version_major', '" + o.layout_major + "')");
        if (!o.layout_minor.empty())
            run("INSERT INTO ut_metadata VALUES ('layout_version_minor', '" + o.layout_minor + "')");
        run("INSERT INTO ut_metadata VALUES ('software_version', 'test'), ('created_utc', "
            "'2026-01-01T00:00:00Z'), "
            "('metric_crs', 'EPSG:3067')");
        sqlite3_stmt *st = nullptr, *rtree_st = nullptr;
        if (o.rtree) {
            run("CREATE VIRTUAL TABLE rtree_ut_arcs_geom USING rtree(id, minx, maxx, miny, maxy)");
            if (err.empty() &&
                sqlite3_prepare_v2(db, "INSERT INTO rtree_ut_arcs_geom VALUES (?1, ?2, ?3, ?4, ?5)", -1, &rtree_st,
                                   nullptr) != SQLITE_OK)
                err = sqlite3_errmsg(db);
        }
        if (err.empty() &&
            sqlite3_prepare_v2(
                db,
                "INSERT INTO ut_arcs (geom, arc_id, source_id, name, road_class, length_m, "
                "w_left_m, w_right_m, h_left_m, h_right_m, coverage_left, coverage_right, "
                "w_left_spread_m, w_right_spread_m, h_left_spread_m, h_right_spread_m, stations, "
                "stations_left, stations_right, h_left_source, h_right_source) VALUES "
                "(?1, ?2, ?3, 'Test street', 'residential', 100.0, ?4, ?5, ?6, ?7, ?8, ?9, ?10, "
                "?11, ?12, ?13, 10, 9, 8, 'measured', 'levels')",
                -1, &st, nullptr) != SQLITE_OK)
            err = sqlite3_errmsg(db);
        for (const TestArc &a : arcs) {
            if (!err.empty()) break;
            const std::vector<uint8_t> blob = a.blob.empty() ? linestring_blob(a.points, o.blob) : a.blob;
            sqlite3_bind_blob(st, 1, blob.data(), static_cast<int>(blob.size()), SQLITE_TRANSIENT);
            sqlite3_bind_int64(st, 2, a.arc_id);
            sqlite3_bind_int64(st, 3, a.source_id);
            const double values[] = {a.w_left_m,        a.w_right_m,        a.h_left_m,
                                     a.h_right_m,       a.coverage_left,    a.coverage_right,
                                     a.w_left_spread_m, a.w_right_spread_m, a.h_left_spread_m,
                                     a.h_right_spread_m};
            for (int i = 0; i < 10; ++i) sqlite3_bind_double(st, 4 + i, values[i]);
            if (sqlite3_step(st) != SQLITE_DONE) err = sqlite3_errmsg(db);
            sqlite3_reset(st);
            if (err.empty() && rtree_st != nullptr && !a.points.empty()) {
                double box[4] = {1e300, -1e300, 1e300, -1e300};  // minx, maxx, miny, maxy
                for (const LonLatDeg &p : a.points) {
                    box[0] = std::min(box[0], p.lon_deg);
                    box[1] = std::max(box[1], p.lon_deg);
                    box[2] = std::min(box[2], p.lat_deg);
                    box[3] = std::max(box[3], p.lat_deg);
                }
                sqlite3_bind_int64(rtree_st, 1, sqlite3_last_insert_rowid(db));
                for (int i = 0; i < 4; ++i) sqlite3_bind_double(rtree_st, 2 + i, box[i]);
                if (sqlite3_step(rtree_st) != SQLITE_DONE) err = sqlite3_errmsg(db);
                sqlite3_reset(rtree_st);
            }
        }
        sqlite3_finalize(st);
        sqlite3_finalize(rtree_st);
    }
    for (const std::string &sql : o.extra_sql) run(sql);
    run("COMMIT");
    sqlite3_close(db);
    return err;
}

}  // namespace ut_test
