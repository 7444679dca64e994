// Reading a trench map with plain SQLite: the file must be a GeoPackage whose project
// tables contain every column of schema/trench_map.sql (embedded at build time).
#include <sqlite3.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "core/angles.hpp"
#include "map/gpkg_geometry.hpp"
#include "map/map_data.hpp"
#include "map/trench_map_schema.h"

namespace ut::map {
namespace {

constexpr int32_t kWgs84SrsId = 4326;

// GeoPackage application ids: 'GPKG' (1.2+) and the older 'GP10', 'GP11'.
constexpr int kGpkgApplicationIds[] = {0x47504B47, 0x47503130, 0x47503131};

class Db {
  public:
    Db() = default;
    Db(const Db &) = delete;
    Db &operator=(const Db &) = delete;
    ~Db() {
        if (db_ != nullptr) sqlite3_close(db_);
    }
    sqlite3 **out() { return &db_; }
    sqlite3 *get() const { return db_; }

  private:
    sqlite3 *db_ = nullptr;
};

class Statement {
  public:
    Statement(sqlite3 *db, const char *sql) { rc_ = sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr); }
    Statement(const Statement &) = delete;
    Statement &operator=(const Statement &) = delete;
    ~Statement() { sqlite3_finalize(stmt_); }
    int prepare_rc() const { return rc_; }
    sqlite3_stmt *get() const { return stmt_; }

  private:
    sqlite3_stmt *stmt_ = nullptr;
    int rc_ = SQLITE_OK;
};

// The first statement on a file is where SQLite notices it is not a database.
ut_status status_from_sqlite(int rc) {
    switch (rc & 0xFF) {
        case SQLITE_NOTADB:
            return UT_ERR_MAP_NOT_GEOPACKAGE;
        case SQLITE_CANTOPEN:
        case SQLITE_PERM:
        case SQLITE_IOERR:
        case SQLITE_BUSY:  // still locked by a writer after the busy timeout
        case SQLITE_LOCKED:
            return UT_ERR_MAP_NOT_FOUND;
        case SQLITE_NOMEM:
            return UT_ERR_OUT_OF_MEMORY;
        default:
            return UT_ERR_MAP_CORRUPT;
    }
}

ut_status table_exists(sqlite3 *db, const char *name, bool *exists) {
    Statement st(db, "SELECT count(*) FROM sqlite_master WHERE type IN ('table','view') AND name = ?1");
    if (st.prepare_rc() != SQLITE_OK) return status_from_sqlite(st.prepare_rc());
    sqlite3_bind_text(st.get(), 1, name, -1, SQLITE_STATIC);
    const int rc = sqlite3_step(st.get());
    if (rc != SQLITE_ROW) return status_from_sqlite(rc);
    *exists = sqlite3_column_int64(st.get(), 0) > 0;
    return UT_OK;
}

ut_status column_names(sqlite3 *db, const std::string &table, std::vector<std::string> *names) {
    names->clear();
    Statement st(db, "SELECT name FROM pragma_table_info(?1)");
    if (st.prepare_rc() != SQLITE_OK) return status_from_sqlite(st.prepare_rc());
    sqlite3_bind_text(st.get(), 1, table.c_str(), -1, SQLITE_TRANSIENT);
    int rc = 0;
    while ((rc = sqlite3_step(st.get())) == SQLITE_ROW) {
        const unsigned char *name = sqlite3_column_text(st.get(), 0);
        if (name != nullptr) names->emplace_back(reinterpret_cast<const char *>(name));
    }
    return rc == SQLITE_DONE ? UT_OK : status_from_sqlite(rc);
}

ut_status check_geopackage(sqlite3 *db) {
    Statement st(db, "PRAGMA application_id");
    if (st.prepare_rc() != SQLITE_OK) return status_from_sqlite(st.prepare_rc());
    const int rc = sqlite3_step(st.get());
    if (rc != SQLITE_ROW) return status_from_sqlite(rc);
    const int application_id = sqlite3_column_int(st.get(), 0);
    bool known_id = false;
    for (int id : kGpkgApplicationIds) known_id = known_id || id == application_id;
    // Some writers leave application_id at 0; the mandatory gpkg_contents table still marks a GeoPackage.
    bool has_contents = false;
    const ut_status s = table_exists(db, "gpkg_contents", &has_contents);
    if (s != UT_OK) return s;
    return (known_id || has_contents) ? UT_OK : UT_ERR_MAP_NOT_GEOPACKAGE;
}

// A strict decimal integer: the metadata values are written by our own extractor.
bool parse_int(const unsigned char *text, long *value) {
    if (text == nullptr) return false;
    const char *s = reinterpret_cast<const char *>(text);
    if (*s == '\0') return false;
    char *end = nullptr;
    errno = 0;
    const long v = std::strtol(s, &end, 10);
    if (errno != 0 || end == s || *end != '\0') return false;
    *value = v;
    return true;
}

ut_status read_metadata_int(sqlite3 *db, const char *key, long *value) {
    Statement st(db, "SELECT value FROM ut_metadata WHERE key = ?1");
    if (st.prepare_rc() != SQLITE_OK) return status_from_sqlite(st.prepare_rc());
    sqlite3_bind_text(st.get(), 1, key, -1, SQLITE_STATIC);
    const int rc = sqlite3_step(st.get());
    if (rc == SQLITE_DONE) return UT_ERR_MAP_CORRUPT;  // the key is required
    if (rc != SQLITE_ROW) return status_from_sqlite(rc);
    if (!parse_int(sqlite3_column_text(st.get(), 0), value)) return UT_ERR_MAP_CORRUPT;
    return UT_OK;
}

ut_status check_version(sqlite3 *db, MapData *data) {
    bool has_metadata = false;
    ut_status s = table_exists(db, "ut_metadata", &has_metadata);
    if (s != UT_OK) return s;
    if (!has_metadata) return UT_ERR_MAP_CORRUPT;
    long major = 0, minor = 0;
    if ((s = read_metadata_int(db, "layout_version_major", &major)) != UT_OK) return s;
    // The major is checked before the columns: another major may legitimately differ.
    if (major != map_schema::kLayoutMajor) return UT_ERR_MAP_VERSION;
    if ((s = read_metadata_int(db, "layout_version_minor", &minor)) != UT_OK) return s;
    if (minor < 0 || minor > 1000000) return UT_ERR_MAP_CORRUPT;
    data->info.layout_version_major = static_cast<int>(major);
    data->info.layout_version_minor = static_cast<int>(minor);
    return UT_OK;
}

ut_status check_tables(sqlite3 *db) {
    Db reference;
    if (sqlite3_open_v2(":memory:", reference.out(), SQLITE_OPEN_READWRITE | SQLITE_OPEN_MEMORY, nullptr) !=
        SQLITE_OK)
        return UT_ERR_OUT_OF_MEMORY;
    if (sqlite3_exec(reference.get(), map_schema::kSql, nullptr, nullptr, nullptr) != SQLITE_OK)
        return UT_ERR_INTERNAL;  // the embedded schema itself failed: a build problem
    std::vector<std::string> tables;
    {
        Statement st(reference.get(),
                     "SELECT name FROM sqlite_master WHERE type = 'table' AND name NOT LIKE 'sqlite_%' "
                     "ORDER BY name");
        if (st.prepare_rc() != SQLITE_OK) return UT_ERR_INTERNAL;
        while (sqlite3_step(st.get()) == SQLITE_ROW)
            tables.emplace_back(reinterpret_cast<const char *>(sqlite3_column_text(st.get(), 0)));
    }
    if (tables.empty()) return UT_ERR_INTERNAL;
    std::vector<std::string> required, present;
    for (const std::string &table : tables) {
        ut_status s = column_names(reference.get(), table, &required);
        if (s != UT_OK) return UT_ERR_INTERNAL;
        if ((s = column_names(db, table, &present)) != UT_OK) return s;
        // Extra columns are fine (a newer minor layout, or extractor additions).
        for (const std::string &column : required) {
            bool found = false;
            for (const std::string &p : present)
                found = found || sqlite3_stricmp(p.c_str(), column.c_str()) == 0;
            if (!found) return UT_ERR_MAP_CORRUPT;
        }
    }
    return UT_OK;
}

bool column_number(sqlite3_stmt *st, int col, double *value) {
    const int type = sqlite3_column_type(st, col);
    if (type != SQLITE_FLOAT && type != SQLITE_INTEGER) return false;
    *value = sqlite3_column_double(st, col);
    return std::isfinite(*value);
}

ut_status read_arcs(sqlite3 *db, MapData *data) {
    Statement st(db,
                 "SELECT arc_id, source_id, geom, w_left_m, w_right_m, h_left_m, h_right_m, coverage_left, "
                 "coverage_right, w_left_spread_m, w_right_spread_m, h_left_spread_m, h_right_spread_m "
                 "FROM ut_arcs ORDER BY arc_id");
    if (st.prepare_rc() != SQLITE_OK) return status_from_sqlite(st.prepare_rc());
    GpkgLineString line;
    int rc = 0;
    while ((rc = sqlite3_step(st.get())) == SQLITE_ROW) {
        sqlite3_stmt *row = st.get();
        if (sqlite3_column_type(row, 0) != SQLITE_INTEGER || sqlite3_column_type(row, 1) != SQLITE_INTEGER)
            return UT_ERR_MAP_CORRUPT;
        Arc arc{};
        arc.arc_id = sqlite3_column_int64(row, 0);
        arc.source_id = sqlite3_column_int64(row, 1);
        double v[10];
        for (int i = 0; i < 10; ++i)
            if (!column_number(row, 3 + i, &v[i])) return UT_ERR_MAP_CORRUPT;
        arc.trench = {v[0], v[1], v[2], v[3]};
        arc.coverage_left = v[4];
        arc.coverage_right = v[5];
        arc.w_left_spread_m = v[6];
        arc.w_right_spread_m = v[7];
        arc.h_left_spread_m = v[8];
        arc.h_right_spread_m = v[9];
        // The schema's CHECK constraints, enforced again: the solver relies on them.
        if (!(v[0] > 0 && v[1] > 0 && v[2] >= 0 && v[3] >= 0)) return UT_ERR_MAP_CORRUPT;
        if (!(v[4] >= 0 && v[4] <= 1 && v[5] >= 0 && v[5] <= 1)) return UT_ERR_MAP_CORRUPT;
        if (!(v[6] >= 0 && v[7] >= 0 && v[8] >= 0 && v[9] >= 0)) return UT_ERR_MAP_CORRUPT;

        if (sqlite3_column_type(row, 2) != SQLITE_BLOB) return UT_ERR_MAP_CORRUPT;
        const auto *blob = static_cast<const uint8_t *>(sqlite3_column_blob(row, 2));
        const int blob_size = sqlite3_column_bytes(row, 2);
        if (parse_gpkg_linestring(blob, static_cast<size_t>(blob_size), &line) != GeometryError::kNone)
            return UT_ERR_MAP_CORRUPT;
        if (line.srs_id != kWgs84SrsId) return UT_ERR_MAP_CORRUPT;

        if (data->lat_rad.size() + line.points.size() > UINT32_MAX / 2) return UT_ERR_OUT_OF_MEMORY;
        arc.first_vertex = static_cast<uint32_t>(data->lat_rad.size());
        for (size_t i = 0; i < line.points.size(); ++i) {
            const LonLat &p = line.points[i];
            // Repeated vertices make zero-length segments with no direction: drop them.
            if (i > 0 && p.lon_deg == line.points[i - 1].lon_deg && p.lat_deg == line.points[i - 1].lat_deg)
                continue;
            data->lat_rad.push_back(p.lat_deg * kRadPerDeg);
            data->lon_rad.push_back(p.lon_deg * kRadPerDeg);
        }
        arc.num_vertices = static_cast<uint32_t>(data->lat_rad.size()) - arc.first_vertex;
        if (arc.num_vertices < 2) return UT_ERR_MAP_CORRUPT;
        data->arcs.push_back(arc);
    }
    if (rc != SQLITE_DONE) return status_from_sqlite(rc);
    return data->arcs.empty() ? UT_ERR_MAP_EMPTY : UT_OK;
}

}  // namespace

ut_status read_map_file(const char *path, MapData *data) {
    Db db;
    // Read-only never creates a missing file; NOMUTEX because the handle stays on this thread.
    const int open_rc = sqlite3_open_v2(path, db.out(), SQLITE_OPEN_READONLY | SQLITE_OPEN_NOMUTEX, nullptr);
    if (open_rc != SQLITE_OK) return open_rc == SQLITE_NOMEM ? UT_ERR_OUT_OF_MEMORY : UT_ERR_MAP_NOT_FOUND;
    // A writer holding a lock briefly is waited for (utrench-extract itself renames a finished file).
    sqlite3_busy_timeout(db.get(), 2000);
    ut_status s = check_geopackage(db.get());
    if (s != UT_OK) return s;
    if ((s = check_version(db.get(), data)) != UT_OK) return s;
    if ((s = check_tables(db.get())) != UT_OK) return s;
    return read_arcs(db.get(), data);
}

}  // namespace ut::map
