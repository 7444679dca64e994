// The C API of the trench map, except ut_map_open (map_open.cpp, the one that needs SQLite):
// a build without the GeoPackage reader (firmware) keeps ut_map_from_arcs and the queries.
// Exceptions stop here.
#include <algorithm>
#include <cmath>
#include <memory>
#include <new>
#include <vector>

#include "core/abi.hpp"
#include "map/map_data.hpp"
#include "map/map_handle.hpp"
#include "map/trench_map_schema.h"
#include "urbantrench/ut.h"

extern "C" {

ut_status ut_map_from_arcs(const ut_arc *arcs, size_t num_arcs, ut_map **map) {
    if (map == nullptr) return UT_ERR_NULL_ARGUMENT;
    *map = nullptr;
    if (arcs == nullptr && num_arcs > 0) return UT_ERR_NULL_ARGUMENT;
    if (num_arcs == 0) return UT_ERR_MAP_EMPTY;
    try {
        for (size_t i = 0; i < num_arcs; ++i) {
            if (arcs[i].lon_lat_deg == nullptr) return UT_ERR_NULL_ARGUMENT;
            if (arcs[i].reserved0 != 0 || !ut::abi::all_zero(arcs[i].reserved, sizeof arcs[i].reserved))
                return UT_ERR_STRUCT_VERSION;
        }
        // In arc_id order, as the GeoPackage reader reads them: the same arcs make the same map.
        std::vector<size_t> order(num_arcs);
        for (size_t i = 0; i < num_arcs; ++i) order[i] = i;
        std::stable_sort(order.begin(), order.end(),
                         [arcs](size_t a, size_t b) { return arcs[a].arc_id < arcs[b].arc_id; });
        auto handle = std::make_unique<ut_map>();
        ut::map::MapData &d = handle->data;
        d.arcs.reserve(num_arcs);
        for (size_t k = 0; k < num_arcs; ++k) {
            const ut_arc &a = arcs[order[k]];
            if (k > 0 && arcs[order[k - 1]].arc_id == a.arc_id) return UT_ERR_MAP_CORRUPT;
            ut::map::Arc arc{};
            arc.arc_id = a.arc_id;
            arc.source_id = a.source_id;
            arc.trench = a.trench;
            arc.coverage_left = a.coverage_left;
            arc.coverage_right = a.coverage_right;
            arc.w_left_spread_m = a.w_left_spread_m;
            arc.w_right_spread_m = a.w_right_spread_m;
            arc.h_left_spread_m = a.h_left_spread_m;
            arc.h_right_spread_m = a.h_right_spread_m;
            const ut_status s = ut::map::append_arc(arc, a.lon_lat_deg, a.num_vertices, &d);
            if (s != UT_OK) return s;
        }
        d.info.layout_version_major = ut::map_schema::kLayoutMajor;
        d.info.layout_version_minor = ut::map_schema::kLayoutMinor;
        ut::map::build_index(&d);
        *map = handle.release();
        return UT_OK;
    } catch (const std::bad_alloc &) {
        return UT_ERR_OUT_OF_MEMORY;
    } catch (...) {
        return UT_ERR_INTERNAL;
    }
}

void ut_map_close(ut_map *map) {
    delete map;
}

ut_status ut_map_info_get(const ut_map *map, ut_map_info *info) {
    if (map == nullptr || info == nullptr) return UT_ERR_NULL_ARGUMENT;
    *info = map->data.info;
    return UT_OK;
}

ut_status ut_map_match(const ut_map *map, double lat_deg, double lon_deg, double heading_deg,
                       double max_distance_m, ut_match *match) {
    if (map == nullptr || match == nullptr) return UT_ERR_NULL_ARGUMENT;
    // The best candidate goes to a local first: *match is written only on success.
    ut_match best;
    size_t count = 0;
    const ut_status s =
        ut::map::query_candidates(map->data, lat_deg, lon_deg, heading_deg, max_distance_m, &best, 1, &count);
    if (s != UT_OK) return s;
    if (count != 1) return UT_ERR_INTERNAL;
    *match = best;
    return UT_OK;
}

ut_status ut_map_candidates(const ut_map *map, double lat_deg, double lon_deg, double heading_deg,
                            double max_distance_m, ut_match *matches, size_t capacity, size_t *count) {
    if (map == nullptr) return UT_ERR_NULL_ARGUMENT;
    return ut::map::query_candidates(map->data, lat_deg, lon_deg, heading_deg, max_distance_m, matches,
                                     capacity, count);
}

ut_status ut_map_region_get(const ut_map *map, ut_map_region *region) {
    if (map == nullptr || region == nullptr) return UT_ERR_NULL_ARGUMENT;
    const ut::map::Region &r = map->data.region;
    ut_map_region out{};
    out.min_lat_deg = r.min_lat_deg;
    out.min_lon_deg = r.min_lon_deg;
    out.max_lat_deg = r.max_lat_deg;
    out.max_lon_deg = r.max_lon_deg;
    out.whole_map = r.whole ? 1 : 0;
    out.memory_bytes = static_cast<uint64_t>(ut::map::memory_bytes(map->data) + sizeof(ut_map) + map->path.capacity());
    *region = out;
    return UT_OK;
}

}  // extern "C"
