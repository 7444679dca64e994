// Building a map in one block (caller memory or one heap block) from any source of arcs:
// the caller's ut_arc array (map_api.cpp) or a UTB blob (map_blob.cpp). Both go through these
// same templates, so the same arcs make the same map, bit for bit, whatever they came in.
//
// A source is a class with (i < num_arcs(), k < num_points(i) or num_openings()):
//   size_t num_arcs() const;
//   ut_status check(size_t i) const;      // what only this source can get wrong (a NULL pointer,
//                                         // reserved fields, a record's ranges); UT_OK else
//   Arc attributes(size_t i) const;       // arc_id, source_id, trench, coverage, spreads
//   uint32_t num_points(size_t i) const;
//   P points(size_t i) const;             // P: double lon(size_t k) const, double lat(size_t k) const
//   size_t num_openings() const;
//   Opening opening(size_t k) const;      // .arc: index of the arc in the source's order
//   void layout(int *major, int *minor) const;  // the map's layout version (ut_map_info)
// Openings are only accepted from a source whose arcs are in strictly ascending arc_id order
// (so that the source's arc index is the map's; check() enforces it for the blob).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <new>

#include <Eigen/Core>

#include "core/angles.hpp"
#include "core/geodesy.hpp"
#include "map/map_data.hpp"
#include "map/map_handle.hpp"
#include "urbantrench/ut.h"

namespace ut::map {

// Points as (lon, lat) pairs of doubles in memory (ut_arc.lon_lat_deg, the reader's vertices).
struct LonLatPairs {
    const double *p;
    double lon(size_t i) const { return p[2 * i]; }
    double lat(size_t i) const { return p[2 * i + 1]; }
};

// The checks of one arc's points and the vertices kept (append_arc in map_data.hpp says
// which): calls keep(lat_rad, lon_rad) for each vertex kept, in order.
template <class Points, class Keep>
ut_status walk_points(const Points &pts, size_t num_points, Keep &&keep, uint32_t *kept) {
    *kept = 0;
    if (num_points > kMaxArcVertices) return UT_ERR_MAP_CORRUPT;
    for (size_t i = 0; i < num_points; ++i) {
        const double lon = pts.lon(i), lat = pts.lat(i);
        if (!(lon >= -180.0 && lon <= 180.0 && lat >= -90.0 && lat <= 90.0)) return UT_ERR_MAP_CORRUPT;
    }
    // The index copies a segment into every grid cell of its bounding box, so the
    // segment and arc limits are what bound one arc's share of memory and open time.
    Eigen::Vector3d previous_ecef_m = Eigen::Vector3d::Zero();
    double arc_length_m = 0.0;
    uint32_t count = 0;
    for (size_t i = 0; i < num_points; ++i) {
        const double lon = pts.lon(i), lat = pts.lat(i);
        // Repeated vertices make zero-length segments with no direction: drop them.
        if (i > 0 && lon == pts.lon(i - 1) && lat == pts.lat(i - 1)) continue;
        const Eigen::Vector3d ecef_m = geodetic_to_ecef({lat * kRadPerDeg, lon * kRadPerDeg, 0.0});
        if (i > 0) {
            const double chord_m = (ecef_m - previous_ecef_m).norm();
            arc_length_m += chord_m;
            if (chord_m > kMaxSegmentLength_m || arc_length_m > kMaxArcLength_m) return UT_ERR_MAP_CORRUPT;
        }
        previous_ecef_m = ecef_m;
        keep(lat * kRadPerDeg, lon * kRadPerDeg);
        ++count;
    }
    *kept = count;
    return count < 2 ? UT_ERR_MAP_CORRUPT : UT_OK;
}

// append_arc() for any points.
template <class Points>
ut_status append_points(Arc arc, const Points &pts, size_t num_points, MapData *data) {
    if (!arc_attributes_valid(arc)) return UT_ERR_MAP_CORRUPT;
    if (num_points > kMaxArcVertices) return UT_ERR_MAP_CORRUPT;
    if (data->lat_rad.size() + num_points > UINT32_MAX / 2) return UT_ERR_OUT_OF_MEMORY;
    arc.first_vertex = static_cast<uint32_t>(data->lat_rad.size());
    uint32_t kept = 0;
    const ut_status s = walk_points(
        pts, num_points,
        [data](double lat_rad, double lon_rad) {
            data->lat_rad.push_back(lat_rad);
            data->lon_rad.push_back(lon_rad);
        },
        &kept);
    if (s != UT_OK) {
        data->lat_rad.resize(arc.first_vertex);
        data->lon_rad.resize(arc.first_vertex);
        return s;
    }
    arc.num_vertices = kept;
    data->arcs.push_back(arc);
    return UT_OK;
}

// What a map of a source takes, counted without building it.
struct ArcsSize {
    size_t num_arcs = 0;
    size_t num_vertices = 0;  // kept: consecutive repeats dropped
    size_t num_cells = 0;
    size_t num_cell_segments = 0;
    size_t num_openings = 0;
    size_t bytes = 0;  // from a kArenaAlign-aligned start
};

// The openings' own checks (ut_map_open's for the ut_openings rows): a valid side and
// interval, at most UT_MAX_OPENINGS_PER_ARC per arc, and the map's order (arc, left side
// first, start, end), so that they are stored as the reader stores them.
inline bool opening_before(const Opening &a, const Opening &b) {
    if (a.arc != b.arc) return a.arc < b.arc;
    if (a.side != b.side) return a.side > b.side;  // +1 (left) first
    if (a.start_m != b.start_m) return a.start_m < b.start_m;
    return a.end_m < b.end_m;
}

// Every check of the build but the duplicate arc_id of an unsorted source (the build sorts),
// and the bytes of the pieces build_in() will cut, in two passes over the source's arcs: the
// vertices' bounding box fixes the grid, then each segment's cells are counted as
// build_index() will list them (the same vertices, the same functions). No allocation.
template <class Source>
ut_status measure(const Source &src, ArcsSize *out) {
    const size_t num_arcs = src.num_arcs();
    if (num_arcs == 0) return UT_ERR_MAP_EMPTY;
    for (size_t i = 0; i < num_arcs; ++i) {
        const ut_status s = src.check(i);
        if (s != UT_OK) return s;
    }
    struct Box {
        double min_lat = HUGE_VAL, min_lon = HUGE_VAL, max_lat = -HUGE_VAL, max_lon = -HUGE_VAL;
    } box;
    size_t num_vertices = 0;
    for (size_t i = 0; i < num_arcs; ++i) {
        if (!arc_attributes_valid(src.attributes(i))) return UT_ERR_MAP_CORRUPT;
        const uint32_t n = src.num_points(i);
        if (n > kMaxArcVertices) return UT_ERR_MAP_CORRUPT;
        if (num_vertices + n > UINT32_MAX / 2) return UT_ERR_OUT_OF_MEMORY;
        uint32_t kept = 0;
        const ut_status s = walk_points(
            src.points(i), n,
            [&box](double lat_rad, double lon_rad) {
                const double lat = lat_rad * kDegPerRad, lon = lon_rad * kDegPerRad;
                box.min_lat = std::min(box.min_lat, lat);
                box.max_lat = std::max(box.max_lat, lat);
                box.min_lon = std::min(box.min_lon, lon);
                box.max_lon = std::max(box.max_lon, lon);
            },
            &kept);
        if (s != UT_OK) return s;
        num_vertices += kept;
    }
    const size_t num_openings = src.num_openings();
    size_t run = 0;  // openings of the current arc so far
    for (size_t k = 0; k < num_openings; ++k) {
        const Opening o = src.opening(k);
        if (o.arc >= num_arcs || (o.side != 1 && o.side != -1) || !opening_valid(o)) return UT_ERR_MAP_CORRUPT;
        if (k > 0) {
            const Opening p = src.opening(k - 1);
            if (opening_before(o, p)) return UT_ERR_MAP_CORRUPT;
            run = p.arc == o.arc ? run + 1 : 0;
        }
        if (run >= UT_MAX_OPENINGS_PER_ARC) return UT_ERR_MAP_CORRUPT;
    }
    struct Segments {
        Grid grid;
        bool first = true;
        double lat_rad = 0, lon_rad = 0;
        double ecef_m[3] = {0, 0, 0};
        size_t count = 0;
    } seg;
    grid_layout(box.min_lat, box.min_lon, box.max_lat, box.max_lon, &seg.grid);
    for (size_t i = 0; i < num_arcs; ++i) {
        seg.first = true;
        uint32_t kept = 0;
        walk_points(
            src.points(i), src.num_points(i),
            [&seg](double lat_rad, double lon_rad) {
                const Eigen::Vector3d e = geodetic_to_ecef({lat_rad, lon_rad, 0.0});
                const double ecef_m[3] = {e.x(), e.y(), e.z()};
                if (!seg.first)
                    seg.count += segment_cell_count(seg.grid, seg.lat_rad, seg.lon_rad, lat_rad, lon_rad,
                                                    chord_between(seg.ecef_m, ecef_m));
                seg.first = false;
                seg.lat_rad = lat_rad;
                seg.lon_rad = lon_rad;
                for (int k = 0; k < 3; ++k) seg.ecef_m[k] = ecef_m[k];
            },
            &kept);
    }
    if (seg.count >= UINT32_MAX) return UT_ERR_OUT_OF_MEMORY;
    ArcsSize z;
    z.num_arcs = num_arcs;
    z.num_vertices = num_vertices;
    z.num_cells = static_cast<size_t>(seg.grid.nx) * static_cast<size_t>(seg.grid.ny);
    z.num_cell_segments = seg.count;
    z.num_openings = num_openings;
    // The pieces in build_in()'s order: the handle, arcs, lat and lon (released by
    // build_index, but an arena does not take bytes back), the openings (none from ut_arc:
    // a piece of 0 bytes), ECEF, along, chord, the grid.
    const size_t nv = num_vertices;
    z.bytes = arena_piece(sizeof(ut_map)) + arena_piece(num_arcs * sizeof(Arc)) + 2 * arena_piece(nv * sizeof(double)) +
              arena_piece(num_openings * sizeof(Opening)) + arena_piece(3 * nv * sizeof(double)) +
              2 * arena_piece(nv * sizeof(double)) + arena_piece((z.num_cells + 1) * sizeof(uint32_t)) +
              arena_piece(z.num_cell_segments * sizeof(CellSegment));
    *out = z;
    return UT_OK;
}

// Builds the map in memory (bytes of it, at least size.bytes + kArenaAlign - 1), the handle
// at its first aligned byte and every array after it. Allocates nothing. On a status the
// handle is destroyed and memory holds garbage.
template <class Source>
ut_status build_in(const Source &src, const ArcsSize &size, void *memory, size_t bytes, ut_map **out) {
    const uintptr_t address = reinterpret_cast<uintptr_t>(memory);
    const uintptr_t aligned = (address + kArenaAlign - 1) & ~static_cast<uintptr_t>(kArenaAlign - 1);
    unsigned char *base = reinterpret_cast<unsigned char *>(aligned);
    Arena arena;
    arena.base = base + arena_piece(sizeof(ut_map));
    arena.size = bytes - (aligned - address) - arena_piece(sizeof(ut_map));
    ut_map *m = ::new (static_cast<void *>(base)) ut_map(arena);
    MapData &d = m->data;
    d.arcs.reserve(size.num_arcs);
    d.lat_rad.reserve(size.num_vertices);
    d.lon_rad.reserve(size.num_vertices);
    ut_status s = UT_OK;
    for (size_t i = 0; i < size.num_arcs && s == UT_OK; ++i)
        s = append_points(src.attributes(i), src.points(i), src.num_points(i), &d);
    // In arc_id order, as the GeoPackage reader reads them: the same arcs make the same map
    // (the vertices stay in the source's order, which no answer depends on).
    std::sort(d.arcs.begin(), d.arcs.end(), [](const Arc &a, const Arc &b) { return a.arc_id < b.arc_id; });
    for (size_t k = 1; k < d.arcs.size() && s == UT_OK; ++k)
        if (d.arcs[k - 1].arc_id == d.arcs[k].arc_id) s = UT_ERR_MAP_CORRUPT;
    if (s == UT_OK && size.num_openings > 0) {
        d.openings.reserve(size.num_openings);
        for (size_t k = 0; k < size.num_openings; ++k) d.openings.push_back(src.opening(k));
    }
    if (s == UT_OK) {
        src.layout(&d.info.layout_version_major, &d.info.layout_version_minor);
        s = build_index(&d);
    }
    if (s != UT_OK) {
        m->~ut_map();
        return s;
    }
    m->block_bytes = bytes;
    *out = m;
    return UT_OK;
}

// The C API's three entry points over a source, its statuses checked in their order
// (the source's own header checks come before: see map_api.cpp and map_blob.cpp).
template <class Source>
ut_status memory_size_of(const Source &src, size_t *bytes) {
    ArcsSize size;
    const ut_status s = measure(src, &size);
    if (s != UT_OK) return s;
    *bytes = size.bytes + kArenaAlign - 1;
    return UT_OK;
}

template <class Source>
ut_status build_in_caller_memory(const Source &src, void *memory, size_t bytes, ut_map **map) {
    try {
        ArcsSize size;
        const ut_status s = measure(src, &size);
        if (s != UT_OK) return s;
        if (bytes < size.bytes + kArenaAlign - 1) return UT_ERR_MEMORY_TOO_SMALL;
        ut_map *m = nullptr;
        const ut_status b = build_in(src, size, memory, bytes, &m);
        if (b != UT_OK) return b;
        m->caller_memory = true;
        *map = m;
        return UT_OK;
    } catch (...) {
        return UT_ERR_INTERNAL;  // no allocation to fail: a bug
    }
}

template <class Source>
ut_status build_in_heap_block(const Source &src, ut_map **map) {
    try {
        ArcsSize size;
        const ut_status s = measure(src, &size);
        if (s != UT_OK) return s;
        // One heap block, built as in caller memory.
        const size_t bytes = size.bytes + kArenaAlign - 1;
        void *block = ::operator new(bytes, std::nothrow);
        if (block == nullptr) return UT_ERR_OUT_OF_MEMORY;
        ut_map *m = nullptr;
        const ut_status b = build_in(src, size, block, bytes, &m);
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

}  // namespace ut::map
