// Reads a trench map's arcs for the tests and benchmarks with SQLite and a GeoPackage
// decoder of their own, so that what the SDK is compared with does not come from the SDK.
#pragma once

#include <sqlite3.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "map/gpkg_test_writer.hpp"

namespace ut_test {

// A GeoPackage LineString decoder of the test's own (both byte orders, any envelope,
// XY/XYZ/XYM/XYZM), so that the arcs compared with come from outside the SDK.
inline bool decode_linestring(const uint8_t *b, size_t n, std::vector<ut_test::LonLatDeg> *out) {
    auto rd = [&](size_t at, size_t len, bool le, uint64_t *v) {
        if (at + len > n) return false;
        uint64_t r = 0;
        for (size_t i = 0; i < len; ++i) r = (r << 8) | b[at + (le ? len - 1 - i : i)];
        *v = r;
        return true;
    };
    if (n < 8 || b[0] != 'G' || b[1] != 'P') return false;
    const size_t env_bytes[] = {0, 32, 48, 48, 64};
    const unsigned env = (b[3] >> 1) & 7u;
    if (env > 4) return false;
    size_t at = 8 + env_bytes[env];
    if (at >= n) return false;
    const bool le = b[at] == 1;
    uint64_t type = 0, count = 0;
    if (!rd(at + 1, 4, le, &type) || !rd(at + 5, 4, le, &count)) return false;
    const uint64_t dims = 2 + (type / 1000 == 1 || type / 1000 == 2 ? 1 : type / 1000 == 3 ? 2 : 0);
    if (type % 1000 != 2) return false;
    at += 9;
    for (uint64_t i = 0; i < count; ++i) {
        uint64_t x = 0, y = 0;
        if (!rd(at, 8, le, &x) || !rd(at + 8, 8, le, &y)) return false;
        double lon, lat;
        std::memcpy(&lon, &x, 8);
        std::memcpy(&lat, &y, 8);
        out->push_back({lon, lat});
        at += 8 * dims;
    }
    return true;
}

// The arcs of a map (geometry, ids, trench); empty when the file cannot be read.
inline std::vector<TestArc> read_test_map_arcs(const std::string &path) {
    std::vector<TestArc> arcs;
    sqlite3 *db = nullptr;
    if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
        sqlite3_close(db);
        return arcs;
    }
    sqlite3_stmt *st = nullptr;
    if (sqlite3_prepare_v2(
            db, "SELECT arc_id, source_id, geom, w_left_m, w_right_m, h_left_m, h_right_m FROM ut_arcs", -1,
            &st, nullptr) == SQLITE_OK) {
        while (sqlite3_step(st) == SQLITE_ROW) {
            TestArc a;
            a.arc_id = sqlite3_column_int64(st, 0);
            a.source_id = sqlite3_column_int64(st, 1);
            if (!decode_linestring(static_cast<const uint8_t *>(sqlite3_column_blob(st, 2)),
                                   static_cast<size_t>(sqlite3_column_bytes(st, 2)), &a.points)) {
                arcs.clear();
                break;
            }
            a.w_left_m = sqlite3_column_double(st, 3);
            a.w_right_m = sqlite3_column_double(st, 4);
            a.h_left_m = sqlite3_column_double(st, 5);
            a.h_right_m = sqlite3_column_double(st, 6);
            arcs.push_back(a);
        }
    }
    sqlite3_finalize(st);
    sqlite3_close(db);
    return arcs;
}

}  // namespace ut_test
