// Reading a trench map with plain SQLite: the file must be a GeoPackage whose project
// tables contain every column of schema/trench_map.sql (embedded at build time).
#include <fcntl.h>
#include <sqlite3.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstddef>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/angles.hpp"
#include "core/geodesy.hpp"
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
    // Read-only and unable to recover a WAL or initialise its index: unreadable, not damaged.
    if ((rc & 0xFF) == SQLITE_READONLY) return UT_ERR_MAP_NOT_FOUND;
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

// Optional tables of layout 1.2 (schema/README.md).
constexpr const char *kOpeningsTable = "ut_openings";
// Optional columns of layout 1.3, which the SDK does not read (schema/README.md).
bool optional_column(const std::string &table, const std::string &column) {
    return table == "ut_arcs" && (column == "ridge_left_m" || column == "ridge_right_m");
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
        // A table added by a later minor may be absent (a map of an older minor); present, it
        // must be whole.
        if (present.empty() && table == kOpeningsTable) continue;
        // Extra columns are fine (a newer minor layout, or extractor additions).
        for (const std::string &column : required) {
            bool found = false;
            for (const std::string &p : present)
                found = found || sqlite3_stricmp(p.c_str(), column.c_str()) == 0;
            if (!found && !optional_column(table, column)) return UT_ERR_MAP_CORRUPT;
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

bool column_count(sqlite3_stmt *st, int col, int64_t *value) {
    if (sqlite3_column_type(st, col) != SQLITE_INTEGER) return false;
    *value = sqlite3_column_int64(st, col);
    return true;
}

// A height source is a word of 1 to 32 lower-case letters or '_'; words beyond those of
// layout 1.1 ("measured", "levels", "parts", "default", "none", "citygml", "cityjson", "raster") are accepted,
// as a later minor may add sources (schema/README.md) and the SDK does not act on them.
bool column_height_source(sqlite3_stmt *st, int col) {
    if (sqlite3_column_type(st, col) != SQLITE_TEXT) return false;
    const char *text = reinterpret_cast<const char *>(sqlite3_column_text(st, col));
    if (text == nullptr || text[0] == '\0') return false;
    int n = 0;
    for (; text[n] != '\0'; ++n)
        if (n >= 32 || !((text[n] >= 'a' && text[n] <= 'z') || text[n] == '_')) return false;
    return true;
}

bool column_text_or_null(sqlite3_stmt *st, int col) {
    const int type = sqlite3_column_type(st, col);
    return type == SQLITE_TEXT || type == SQLITE_NULL;
}

// The schema's CHECK and UNIQUE constraints, enforced again (a file need not have been
// written with them, and the solver relies on them), with the stations' own consistency:
// the extractor casts only from stations outside every footprint.
bool attributes_valid(sqlite3_stmt *row) {
    double length_m = 0;
    if (!column_number(row, 13, &length_m) || !(length_m > 0)) return false;
    int64_t stations = 0, left = 0, right = 0, inside = 0;
    if (!column_count(row, 14, &stations) || !column_count(row, 15, &left) || !column_count(row, 16, &right) ||
        !column_count(row, 17, &inside))
        return false;
    if (stations < 1 || left < 0 || right < 0 || inside < 0 || inside > stations) return false;
    if (left > stations - inside || right > stations - inside) return false;
    return column_height_source(row, 18) && column_height_source(row, 19) && column_text_or_null(row, 20) &&
           column_text_or_null(row, 21);
}

#define UT_ARC_COLUMNS                                                                              \
    "SELECT arc_id, source_id, geom, w_left_m, w_right_m, h_left_m, h_right_m, coverage_left, "     \
    "coverage_right, w_left_spread_m, w_right_spread_m, h_left_spread_m, h_right_spread_m, "        \
    "length_m, stations, stations_left, stations_right, stations_inside, h_left_source, "           \
    "h_right_source, name, road_class "

// The GeoPackage R-tree of ut_arcs.geom (GeoPackage 1.3, extension gpkg_rtree_index): its
// rows are (id = ut_arcs.fid, minx, maxx, miny, maxy), float32 boxes rounded outward, so it
// returns every arc whose box meets the region and perhaps a few more, which the exact
// test on the vertices drops. "+arc_id" keeps SQLite from walking the arc_id index over the
// whole table to avoid the sort: the region's rows are fetched by fid, then sorted.
constexpr const char *kRegionSql = UT_ARC_COLUMNS
    "FROM ut_arcs WHERE fid IN (SELECT id FROM rtree_ut_arcs_geom "
    "WHERE maxx >= ?1 AND minx <= ?2 AND maxy >= ?3 AND miny <= ?4) ORDER BY +arc_id";
// Without an R-tree (or one SQLite cannot read): every row, filtered here. Bounded memory,
// but the time of a full read.
constexpr const char *kAllSql = UT_ARC_COLUMNS "FROM ut_arcs ORDER BY arc_id";

ut_status has_rtree(sqlite3 *db, bool *has) {
    bool exists = false;
    const ut_status s = table_exists(db, "rtree_ut_arcs_geom", &exists);
    if (s != UT_OK) return s;
    // Registered as the arcs' index, and readable by this SQLite (the rtree module is
    // optional in SQLite builds): else the full read.
    *has = false;
    if (!exists) return UT_OK;
    Statement probe(db, "SELECT id FROM rtree_ut_arcs_geom WHERE minx <= 0 LIMIT 0");
    *has = probe.prepare_rc() == SQLITE_OK;
    return UT_OK;
}

bool box_meets(const GpkgLineString &line, const Region &r) {
    double lat_lo = HUGE_VAL, lat_hi = -HUGE_VAL, lon_lo = HUGE_VAL, lon_hi = -HUGE_VAL;
    for (const LonLat &p : line.points) {
        lat_lo = std::min(lat_lo, p.lat_deg);
        lat_hi = std::max(lat_hi, p.lat_deg);
        lon_lo = std::min(lon_lo, p.lon_deg);
        lon_hi = std::max(lon_hi, p.lon_deg);
    }
    return lat_hi >= r.min_lat_deg && lat_lo <= r.max_lat_deg && lon_hi >= r.min_lon_deg && lon_lo <= r.max_lon_deg;
}

ut_status read_arcs(sqlite3 *db, MapData *data, const Region *region, SourceVertices *source) {
    bool rtree = false;
    if (region != nullptr) {
        const ut_status s = has_rtree(db, &rtree);
        if (s != UT_OK) return s;
    }
    Statement st(db, rtree ? kRegionSql : kAllSql);
    if (st.prepare_rc() != SQLITE_OK) return status_from_sqlite(st.prepare_rc());
    if (rtree) {
        // The R-tree holds float32 boxes: widen the query by 1e-4 deg, several float32 ulps at
        // any longitude (the vertices decide exactly below).
        sqlite3_bind_double(st.get(), 1, region->min_lon_deg - 1e-4);
        sqlite3_bind_double(st.get(), 2, region->max_lon_deg + 1e-4);
        sqlite3_bind_double(st.get(), 3, region->min_lat_deg - 1e-4);
        sqlite3_bind_double(st.get(), 4, region->max_lat_deg + 1e-4);
    }
    GpkgLineString line;
    int rc = 0;
    while ((rc = sqlite3_step(st.get())) == SQLITE_ROW) {
        sqlite3_stmt *row = st.get();
        if (sqlite3_column_type(row, 0) != SQLITE_INTEGER || sqlite3_column_type(row, 1) != SQLITE_INTEGER)
            return UT_ERR_MAP_CORRUPT;
        Arc arc{};
        arc.arc_id = sqlite3_column_int64(row, 0);
        arc.source_id = sqlite3_column_int64(row, 1);
        // Rows come sorted by arc_id, so a repeated id is the previous row's.
        if (!data->arcs.empty() && data->arcs.back().arc_id == arc.arc_id) return UT_ERR_MAP_CORRUPT;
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
        if (!(v[0] > 0 && v[1] > 0 && v[2] >= 0 && v[3] >= 0)) return UT_ERR_MAP_CORRUPT;
        if (!(v[4] >= 0 && v[4] <= 1 && v[5] >= 0 && v[5] <= 1)) return UT_ERR_MAP_CORRUPT;
        if (!(v[6] >= 0 && v[7] >= 0 && v[8] >= 0 && v[9] >= 0)) return UT_ERR_MAP_CORRUPT;
        if (!attributes_valid(row)) return UT_ERR_MAP_CORRUPT;

        if (sqlite3_column_type(row, 2) != SQLITE_BLOB) return UT_ERR_MAP_CORRUPT;
        const auto *blob = static_cast<const uint8_t *>(sqlite3_column_blob(row, 2));
        const int blob_size = sqlite3_column_bytes(row, 2);
        if (parse_gpkg_linestring(blob, static_cast<size_t>(blob_size), &line, kMaxArcVertices) !=
            GeometryError::kNone)
            return UT_ERR_MAP_CORRUPT;
        if (line.srs_id != kWgs84SrsId) return UT_ERR_MAP_CORRUPT;
        if (region != nullptr && !box_meets(line, *region)) continue;

        // The vertices, the size limits and the copy: the same for every source (map_arcs.cpp).
        static_assert(sizeof(LonLat) == 2 * sizeof(double) && offsetof(LonLat, lat_deg) == sizeof(double),
                      "LonLat is a lon, lat pair of doubles");
        const ut_status appended =
            line.points.empty() ? UT_ERR_MAP_CORRUPT
                                : append_arc(arc, &line.points[0].lon_deg, line.points.size(), data);
        if (appended != UT_OK) return appended;
        if (source != nullptr) {
            for (const LonLat &p : line.points) source->lon_lat_deg.insert(source->lon_lat_deg.end(), {p.lon_deg, p.lat_deg});
            source->counts.push_back(static_cast<uint32_t>(line.points.size()));
        }
    }
    if (rc != SQLITE_DONE) return status_from_sqlite(rc);
    return data->arcs.empty() ? UT_ERR_MAP_EMPTY : UT_OK;
}

// The openings of the loaded arcs (layout 1.2, optional): per arc through the table's arc_id
// index, so a region map reads only its own. Checked as the schema says, with the SDK's own
// limits (UT_MAX_OPENINGS_PER_ARC per arc, opening_valid()).
ut_status read_openings(sqlite3 *db, MapData *data) {
    data->openings.clear();
    bool exists = false;
    ut_status s = table_exists(db, kOpeningsTable, &exists);
    if (s != UT_OK || !exists) return s;
    Statement st(db,
                 "SELECT side, start_m, end_m FROM ut_openings WHERE arc_id = ?1 ORDER BY side, start_m, end_m");
    if (st.prepare_rc() != SQLITE_OK) return status_from_sqlite(st.prepare_rc());
    for (size_t a = 0; a < data->arcs.size(); ++a) {
        const Arc &arc = data->arcs[a];
        sqlite3_reset(st.get());
        sqlite3_bind_int64(st.get(), 1, arc.arc_id);
        int rc = 0, n = 0;
        while ((rc = sqlite3_step(st.get())) == SQLITE_ROW) {
            if (++n > UT_MAX_OPENINGS_PER_ARC) return UT_ERR_MAP_CORRUPT;
            const char *side = reinterpret_cast<const char *>(sqlite3_column_text(st.get(), 0));
            Opening o{};
            o.arc = static_cast<uint32_t>(a);
            if (side != nullptr && std::strcmp(side, "left") == 0)
                o.side = +1;
            else if (side != nullptr && std::strcmp(side, "right") == 0)
                o.side = -1;
            else
                return UT_ERR_MAP_CORRUPT;
            if (!column_number(st.get(), 1, &o.start_m) || !column_number(st.get(), 2, &o.end_m))
                return UT_ERR_MAP_CORRUPT;
            if (!opening_valid(o)) return UT_ERR_MAP_CORRUPT;
            data->openings.push_back(o);
        }
        if (rc != SQLITE_DONE) return status_from_sqlite(rc);
    }
    return UT_OK;
}

ut_status read_open_database(sqlite3 *db, MapData *data, const Region *region, SourceVertices *source) {
    // A writer holding a lock briefly is waited for (utrench-extract itself renames a finished file).
    sqlite3_busy_timeout(db, 2000);
    ut_status s = check_geopackage(db);
    if (s != UT_OK) return s;
    if ((s = check_version(db, data)) != UT_OK) return s;
    if ((s = check_tables(db)) != UT_OK) return s;
    if ((s = read_arcs(db, data, region, source)) != UT_OK) return s;
    return read_openings(db, data);
}

bool same_file(const struct stat &a, const struct stat &b) {
    return a.st_dev == b.st_dev && a.st_ino == b.st_ino && a.st_size == b.st_size &&
           a.st_mtim.tv_sec == b.st_mtim.tv_sec && a.st_mtim.tv_nsec == b.st_mtim.tv_nsec;
}

// Only regular files are handed to SQLite: its open() carries no O_NONBLOCK, so a FIFO
// (as the map or as the journal it looks for beside it) would block it forever, and a
// device is no map. Our own open cannot block. A file swapped for a FIFO between this
// check and SQLite's open still would: only someone who can write the folder can do that.
ut_status check_regular(const std::string &path, bool must_exist) {
    struct stat by_name {};
    if (stat(path.c_str(), &by_name) != 0) return must_exist || errno != ENOENT ? UT_ERR_MAP_NOT_FOUND : UT_OK;
    if (!S_ISREG(by_name.st_mode)) return UT_ERR_MAP_NOT_FOUND;
    const int fd = open(path.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
    if (fd < 0) return UT_ERR_MAP_NOT_FOUND;
    struct stat by_fd {};
    const bool ok = fstat(fd, &by_fd) == 0 && S_ISREG(by_fd.st_mode) && same_file(by_name, by_fd);
    close(fd);
    return ok ? UT_OK : UT_ERR_MAP_NOT_FOUND;
}

bool copy_regular_file(const std::string &from, const std::string &to, struct stat *copied) {
    const int in = open(from.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
    if (in < 0) return false;
    bool ok = fstat(in, copied) == 0 && S_ISREG(copied->st_mode);
    const int out = ok ? open(to.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600) : -1;
    ok = ok && out >= 0;
    char buffer[1 << 16];
    while (ok) {
        const ssize_t n = read(in, buffer, sizeof buffer);
        if (n == 0) break;
        if (n < 0) {
            ok = errno == EINTR;
            continue;
        }
        for (ssize_t done = 0; ok && done < n;) {
            const ssize_t w = write(out, buffer + done, static_cast<size_t>(n - done));
            if (w < 0 && errno == EINTR) continue;
            ok = w > 0;
            done += w > 0 ? w : 0;
        }
    }
    if (out >= 0) ok = close(out) == 0 && ok;
    close(in);
    return ok;
}

// A private folder holding a copy of the map and its journal, removed with everything in it.
class PrivateCopy {
  public:
    PrivateCopy() {
        const char *tmp = std::getenv("TMPDIR");
        std::string pattern = std::string(tmp != nullptr && *tmp != '\0' ? tmp : "/tmp") + "/ut_map_XXXXXX";
        if (mkdtemp(&pattern[0]) != nullptr) dir_ = pattern;
    }
    PrivateCopy(const PrivateCopy &) = delete;
    PrivateCopy &operator=(const PrivateCopy &) = delete;
    ~PrivateCopy() {
        if (dir_.empty()) return;
        for (const char *suffix : {"", "-journal"}) unlink((map() + suffix).c_str());
        rmdir(dir_.c_str());
    }
    bool ok() const { return !dir_.empty(); }
    std::string map() const { return dir_ + "/map.gpkg"; }

  private:
    std::string dir_;
};

// A writer that died mid-transaction left a hot journal: the file holds part of the
// uncommitted write, the journal the pages that undo it, and only a connection with write
// access may roll it back. The map stays untouched: the rollback happens on a private copy
// of the two files, from which the committed state is read.
ut_status read_rolled_back_copy(const std::string &path, MapData *data, const Region *region,
                                SourceVertices *source) {
    const std::string journal = path + "-journal";
    PrivateCopy copy;
    if (!copy.ok()) return UT_ERR_MAP_NOT_FOUND;
    struct stat journal_copied {}, map_copied {}, journal_after {};
    // Journal first: a recovery by someone else in between deletes or rewrites it, which
    // the check below sees.
    if (!copy_regular_file(journal, copy.map() + "-journal", &journal_copied) ||
        !copy_regular_file(path, copy.map(), &map_copied))
        return UT_ERR_MAP_NOT_FOUND;
    if (stat(journal.c_str(), &journal_after) != 0 || !same_file(journal_copied, journal_after))
        return UT_ERR_MAP_NOT_FOUND;
    Db db;
    if (sqlite3_open_v2(copy.map().c_str(), db.out(), SQLITE_OPEN_READWRITE | SQLITE_OPEN_NOMUTEX, nullptr) !=
        SQLITE_OK)
        return UT_ERR_MAP_NOT_FOUND;
    return read_open_database(db.get(), data, region, source);
}

ut_status finish_read(ut_status s, MapData *data, const Region *region) {
    if (s == UT_OK && region != nullptr) data->region = *region;
    return s;
}

}  // namespace

ut_status read_map_file(const char *path, MapData *data, const Region *region, SourceVertices *source) {
    // SQLite keeps its journal beside the file a symbolic link points to, so all checks are
    // made on that file.
    char *resolved = realpath(path, nullptr);
    if (resolved == nullptr) return errno == ENOMEM ? UT_ERR_OUT_OF_MEMORY : UT_ERR_MAP_NOT_FOUND;
    const std::string real_path(resolved);
    std::free(resolved);
    ut_status s = check_regular(real_path, true);
    for (const char *suffix : {"-journal", "-wal", "-shm"})
        if (s == UT_OK) s = check_regular(real_path + suffix, false);
    if (s != UT_OK) return s;

    bool hot_journal = false;
    {
        Db db;
        // Read-only never creates a missing file; NOMUTEX because the handle stays on this thread.
        const int open_rc =
            sqlite3_open_v2(real_path.c_str(), db.out(), SQLITE_OPEN_READONLY | SQLITE_OPEN_NOMUTEX, nullptr);
        if (open_rc != SQLITE_OK) return open_rc == SQLITE_NOMEM ? UT_ERR_OUT_OF_MEMORY : UT_ERR_MAP_NOT_FOUND;
        sqlite3_extended_result_codes(db.get(), 1);
        // Reading the header is where SQLite finds a hot journal it may not roll back.
        {
            Statement probe(db.get(), "PRAGMA schema_version");
            const int rc = probe.prepare_rc() == SQLITE_OK ? sqlite3_step(probe.get()) : probe.prepare_rc();
            hot_journal = rc == SQLITE_READONLY_ROLLBACK;
        }
        if (!hot_journal) return finish_read(read_open_database(db.get(), data, region, source), data, region);
    }
    return finish_read(read_rolled_back_copy(real_path, data, region, source), data, region);
}

}  // namespace ut::map
