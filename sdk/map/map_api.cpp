// The C API of the trench map, except ut_map_open (map_open.cpp, the one that needs SQLite):
// a build without the GeoPackage reader (firmware) keeps ut_map_from_arcs (and its
// caller-memory form ut_map_from_arcs_in, which allocates nothing) and the queries.
// Exceptions stop here.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <new>

#include <Eigen/Core>

#include "core/abi.hpp"
#include "core/angles.hpp"
#include "core/geodesy.hpp"
#include "map/map_data.hpp"
#include "map/map_handle.hpp"
#include "map/trench_map_schema.h"
#include "urbantrench/ut.h"

namespace {

using ut::map::arena_piece;

// What a map of these arcs takes, counted without building it.
struct ArcsSize {
    size_t num_arcs = 0;
    size_t num_vertices = 0;  // kept: consecutive repeats dropped
    size_t num_cells = 0;
    size_t num_cell_segments = 0;
    size_t bytes = 0;  // from a kArenaAlign-aligned start
};

ut::map::Arc to_arc(const ut_arc &a) {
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

// Every check of ut_map_from_arcs but the duplicate arc_id (which needs the arcs sorted),
// and the bytes of the pieces build_in() will cut, in two passes over the caller's arcs: the
// vertices' bounding box fixes the grid, then each segment's cells are counted as
// build_index() will list them (the same vertices, the same functions). No allocation.
ut_status measure(const ut_arc *arcs, size_t num_arcs, ArcsSize *out) {
    if (arcs == nullptr && num_arcs > 0) return UT_ERR_NULL_ARGUMENT;
    if (num_arcs == 0) return UT_ERR_MAP_EMPTY;
    for (size_t i = 0; i < num_arcs; ++i) {
        if (arcs[i].lon_lat_deg == nullptr) return UT_ERR_NULL_ARGUMENT;
        if (arcs[i].reserved0 != 0 || !ut::abi::all_zero(arcs[i].reserved, sizeof arcs[i].reserved))
            return UT_ERR_STRUCT_VERSION;
    }
    struct Box {
        double min_lat = HUGE_VAL, min_lon = HUGE_VAL, max_lat = -HUGE_VAL, max_lon = -HUGE_VAL;
    } box;
    size_t num_vertices = 0;
    for (size_t i = 0; i < num_arcs; ++i) {
        if (!ut::map::arc_attributes_valid(to_arc(arcs[i]))) return UT_ERR_MAP_CORRUPT;
        if (arcs[i].num_vertices > ut::map::kMaxArcVertices) return UT_ERR_MAP_CORRUPT;
        if (num_vertices + arcs[i].num_vertices > UINT32_MAX / 2) return UT_ERR_OUT_OF_MEMORY;
        uint32_t kept = 0;
        const ut_status s = ut::map::walk_arc_points(
            arcs[i].lon_lat_deg, arcs[i].num_vertices,
            [](void *context, double lat_rad, double lon_rad) {
                Box *b = static_cast<Box *>(context);
                const double lat = lat_rad * ut::kDegPerRad, lon = lon_rad * ut::kDegPerRad;
                b->min_lat = std::min(b->min_lat, lat);
                b->max_lat = std::max(b->max_lat, lat);
                b->min_lon = std::min(b->min_lon, lon);
                b->max_lon = std::max(b->max_lon, lon);
            },
            &box, &kept);
        if (s != UT_OK) return s;
        num_vertices += kept;
    }
    struct Segments {
        ut::map::Grid grid;
        bool first = true;
        double lat_rad = 0, lon_rad = 0;
        double ecef_m[3] = {0, 0, 0};
        size_t count = 0;
    } seg;
    ut::map::grid_layout(box.min_lat, box.min_lon, box.max_lat, box.max_lon, &seg.grid);
    for (size_t i = 0; i < num_arcs; ++i) {
        seg.first = true;
        uint32_t kept = 0;
        ut::map::walk_arc_points(
            arcs[i].lon_lat_deg, arcs[i].num_vertices,
            [](void *context, double lat_rad, double lon_rad) {
                Segments *g = static_cast<Segments *>(context);
                const Eigen::Vector3d e = ut::geodetic_to_ecef({lat_rad, lon_rad, 0.0});
                const double ecef_m[3] = {e.x(), e.y(), e.z()};
                if (!g->first)
                    g->count += ut::map::segment_cell_count(g->grid, g->lat_rad, g->lon_rad, lat_rad, lon_rad,
                                                            ut::map::chord_between(g->ecef_m, ecef_m));
                g->first = false;
                g->lat_rad = lat_rad;
                g->lon_rad = lon_rad;
                for (int k = 0; k < 3; ++k) g->ecef_m[k] = ecef_m[k];
            },
            &seg, &kept);
    }
    if (seg.count >= UINT32_MAX) return UT_ERR_OUT_OF_MEMORY;
    ArcsSize z;
    z.num_arcs = num_arcs;
    z.num_vertices = num_vertices;
    z.num_cells = static_cast<size_t>(seg.grid.nx) * static_cast<size_t>(seg.grid.ny);
    z.num_cell_segments = seg.count;
    // The pieces in build_in()'s order: the handle, arcs, lat and lon (released by
    // build_index, but an arena does not take bytes back), ECEF, along, chord, the grid.
    const size_t nv = num_vertices;
    z.bytes = arena_piece(sizeof(ut_map)) + arena_piece(num_arcs * sizeof(ut::map::Arc)) +
              2 * arena_piece(nv * sizeof(double)) + arena_piece(3 * nv * sizeof(double)) +
              2 * arena_piece(nv * sizeof(double)) + arena_piece((z.num_cells + 1) * sizeof(uint32_t)) +
              arena_piece(z.num_cell_segments * sizeof(ut::map::CellSegment));
    *out = z;
    return UT_OK;
}

// Builds the map in memory (bytes of it, at least size.bytes + kArenaAlign - 1), the handle
// at its first aligned byte and every array after it. Allocates nothing.
ut_status build_in(const ut_arc *arcs, const ArcsSize &size, void *memory, size_t bytes, ut_map **out) {
    const uintptr_t address = reinterpret_cast<uintptr_t>(memory);
    const uintptr_t aligned = (address + ut::map::kArenaAlign - 1) & ~static_cast<uintptr_t>(ut::map::kArenaAlign - 1);
    unsigned char *base = reinterpret_cast<unsigned char *>(aligned);
    ut::map::Arena arena;
    arena.base = base + arena_piece(sizeof(ut_map));
    arena.size = bytes - (aligned - address) - arena_piece(sizeof(ut_map));
    ut_map *m = ::new (static_cast<void *>(base)) ut_map(arena);
    ut::map::MapData &d = m->data;
    d.arcs.reserve(size.num_arcs);
    d.lat_rad.reserve(size.num_vertices);
    d.lon_rad.reserve(size.num_vertices);
    ut_status s = UT_OK;
    for (size_t i = 0; i < size.num_arcs && s == UT_OK; ++i)
        s = ut::map::append_arc(to_arc(arcs[i]), arcs[i].lon_lat_deg, arcs[i].num_vertices, &d);
    // In arc_id order, as the GeoPackage reader reads them: the same arcs make the same map
    // (the vertices stay in the caller's order, which no answer depends on).
    std::sort(d.arcs.begin(), d.arcs.end(),
              [](const ut::map::Arc &a, const ut::map::Arc &b) { return a.arc_id < b.arc_id; });
    for (size_t k = 1; k < d.arcs.size() && s == UT_OK; ++k)
        if (d.arcs[k - 1].arc_id == d.arcs[k].arc_id) s = UT_ERR_MAP_CORRUPT;
    if (s == UT_OK) {
        d.info.layout_version_major = ut::map_schema::kLayoutMajor;
        d.info.layout_version_minor = ut::map_schema::kLayoutMinor;
        s = ut::map::build_index(&d);
    }
    if (s != UT_OK) {
        m->~ut_map();
        return s;
    }
    m->block_bytes = bytes;
    *out = m;
    return UT_OK;
}

}  // namespace

extern "C" {

ut_status ut_map_from_arcs_memory_size(const ut_arc *arcs, size_t num_arcs, size_t *bytes) {
    if (bytes == nullptr) return UT_ERR_NULL_ARGUMENT;
    *bytes = 0;
    ArcsSize size;
    const ut_status s = measure(arcs, num_arcs, &size);
    if (s != UT_OK) return s;
    *bytes = size.bytes + ut::map::kArenaAlign - 1;
    return UT_OK;
}

ut_status ut_map_from_arcs_in(const ut_arc *arcs, size_t num_arcs, void *memory, size_t bytes, ut_map **map) {
    if (map == nullptr) return UT_ERR_NULL_ARGUMENT;
    *map = nullptr;
    if (memory == nullptr) return UT_ERR_NULL_ARGUMENT;
    try {
        ArcsSize size;
        const ut_status s = measure(arcs, num_arcs, &size);
        if (s != UT_OK) return s;
        if (bytes < size.bytes + ut::map::kArenaAlign - 1) return UT_ERR_MEMORY_TOO_SMALL;
        ut_map *m = nullptr;
        const ut_status b = build_in(arcs, size, memory, bytes, &m);
        if (b != UT_OK) return b;
        m->caller_memory = true;
        *map = m;
        return UT_OK;
    } catch (...) {
        return UT_ERR_INTERNAL;  // no allocation to fail: a bug
    }
}

ut_status ut_map_from_arcs(const ut_arc *arcs, size_t num_arcs, ut_map **map) {
    if (map == nullptr) return UT_ERR_NULL_ARGUMENT;
    *map = nullptr;
    try {
        ArcsSize size;
        const ut_status s = measure(arcs, num_arcs, &size);
        if (s != UT_OK) return s;
        // One heap block, built as ut_map_from_arcs_in builds in the caller's.
        const size_t bytes = size.bytes + ut::map::kArenaAlign - 1;
        void *block = ::operator new(bytes, std::nothrow);
        if (block == nullptr) return UT_ERR_OUT_OF_MEMORY;
        ut_map *m = nullptr;
        const ut_status b = build_in(arcs, size, block, bytes, &m);
        if (b != UT_OK) {
            ::operator delete(block);
            return b;
        }
        m->heap_block = block;
        *map = m;
        return UT_OK;
    } catch (...) {
        return UT_ERR_INTERNAL;
    }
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
