// The C API of the trench map, except ut_map_open (map_open.cpp, the one that needs SQLite)
// and ut_map_from_blob (map_blob.cpp): a build without the GeoPackage reader (firmware) keeps
// ut_map_from_arcs (and its caller-memory form ut_map_from_arcs_in, which allocates nothing;
// both built by map_build.hpp) and the queries.
// Exceptions stop here.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <new>

#include <Eigen/Core>

#include "core/abi.hpp"
#include "core/angles.hpp"
#include "core/geodesy.hpp"
#include "map/map_build.hpp"
#include "map/map_data.hpp"
#include "map/map_handle.hpp"
#include "map/trench_map_schema.h"
#include "urbantrench/ut.h"

namespace {

// The caller's ut_arc array as a source of map_build.hpp.
struct UtArcSource {
    const ut_arc *arcs;
    size_t n;
    size_t num_arcs() const { return n; }
    ut_status check(size_t i) const {
        if (arcs[i].lon_lat_deg == nullptr) return UT_ERR_NULL_ARGUMENT;
        if (arcs[i].reserved0 != 0 || !ut::abi::all_zero(arcs[i].reserved, sizeof arcs[i].reserved))
            return UT_ERR_STRUCT_VERSION;
        return UT_OK;
    }
    ut::map::Arc attributes(size_t i) const {
        const ut_arc &a = arcs[i];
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
        return arc;
    }
    uint32_t num_points(size_t i) const { return arcs[i].num_vertices; }
    ut::map::LonLatPairs points(size_t i) const { return ut::map::LonLatPairs{arcs[i].lon_lat_deg}; }
    size_t num_openings() const { return 0; }
    ut::map::Opening opening(size_t) const { return ut::map::Opening{}; }
    // The map's layout version is the one this SDK reads.
    void layout(int *major, int *minor) const {
        *major = ut::map_schema::kLayoutMajor;
        *minor = ut::map_schema::kLayoutMinor;
    }
};

}  // namespace

extern "C" {

ut_status ut_map_from_arcs_memory_size(const ut_arc *arcs, size_t num_arcs, size_t *bytes) {
    if (bytes == nullptr) return UT_ERR_NULL_ARGUMENT;
    *bytes = 0;
    if (arcs == nullptr && num_arcs > 0) return UT_ERR_NULL_ARGUMENT;
    return ut::map::memory_size_of(UtArcSource{arcs, num_arcs}, bytes);
}

ut_status ut_map_from_arcs_in(const ut_arc *arcs, size_t num_arcs, void *memory, size_t bytes, ut_map **map) {
    if (map == nullptr) return UT_ERR_NULL_ARGUMENT;
    *map = nullptr;
    if (memory == nullptr || (arcs == nullptr && num_arcs > 0)) return UT_ERR_NULL_ARGUMENT;
    return ut::map::build_in_caller_memory(UtArcSource{arcs, num_arcs}, memory, bytes, map);
}

ut_status ut_map_from_arcs(const ut_arc *arcs, size_t num_arcs, ut_map **map) {
    if (map == nullptr) return UT_ERR_NULL_ARGUMENT;
    *map = nullptr;
    if (arcs == nullptr && num_arcs > 0) return UT_ERR_NULL_ARGUMENT;
    return ut::map::build_in_heap_block(UtArcSource{arcs, num_arcs}, map);
}

void ut_map_close(ut_map *map) {
    if (map == nullptr) return;
    if (map->heap_block != nullptr) {
        void *block = map->heap_block;
        map->~ut_map();
        ::operator delete(block);
    } else if (map->caller_memory) {
        map->~ut_map();  // the memory stays the caller's
    } else {
        delete map;
    }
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
    // A map built in one block (ut_map_from_arcs, _in) holds all of that block.
    out.memory_bytes = map->block_bytes != 0
                           ? static_cast<uint64_t>(map->block_bytes)
                           : static_cast<uint64_t>(ut::map::memory_bytes(map->data) + sizeof(ut_map) + map->path.capacity());
    *region = out;
    return UT_OK;
}

}  // extern "C"
