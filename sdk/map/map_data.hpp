// In-memory trench map: arcs, vertices and a uniform grid over segments, built once at
// ut_map_open() and immutable afterwards (so queries are thread-safe and allocation-free).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <new>
#include <type_traits>
#include <vector>

#include "urbantrench/ut.h"

namespace ut::map {

// Limits on one arc (documented at ut_map_open). A segment is copied into every grid cell
// of its bounding box, so its length bounds its cells and the arc's length their sum:
// an arc at these limits costs at most about 1 MB to index, a real street arc a few kB.
inline constexpr uint32_t kMaxArcVertices = 10000;   // OSM allows 2000 nodes per way
inline constexpr double kMaxSegmentLength_m = 5000.0;  // chord between two vertices
inline constexpr double kMaxArcLength_m = 50000.0;    // sum of the chords

// One block of memory the map's arrays are cut from, in order, never returned one by one:
// the caller's (ut_map_from_arcs_in) or one heap block (ut_map_from_arcs). Every piece starts
// on a kArenaAlign boundary of the block and takes a multiple of it, so the bytes a build
// takes do not depend on where the block lies or on the order of the pieces
// (arcs_memory_bytes() sums the same pieces).
inline constexpr size_t kArenaAlign = 16;
struct Arena {
    unsigned char *base = nullptr;  // kArenaAlign-aligned
    size_t size = 0;
    size_t used = 0;
};
inline size_t arena_piece(size_t bytes) {
    return (bytes + kArenaAlign - 1) / kArenaAlign * kArenaAlign;
}
// nullptr when the piece does not fit (the build sizes the block first, so it never happens).
inline void *arena_take(Arena *a, size_t bytes) {
    const size_t piece = arena_piece(bytes);
    if (piece > a->size - a->used) return nullptr;
    void *p = a->base + a->used;
    a->used += piece;
    return p;
}

// The arrays' allocator: the heap (no arena, the GeoPackage reader's growing arrays) or an
// arena, whose arrays are sized once (reserve / resize of an empty array) and never grow.
template <typename T>
struct MapAllocator {
    using value_type = T;
    using propagate_on_container_copy_assignment = std::true_type;
    using propagate_on_container_move_assignment = std::true_type;
    using propagate_on_container_swap = std::true_type;
    using is_always_equal = std::false_type;
    Arena *arena = nullptr;
    MapAllocator() noexcept = default;
    explicit MapAllocator(Arena *a) noexcept : arena(a) {}
    template <typename U>
    MapAllocator(const MapAllocator<U> &o) noexcept : arena(o.arena) {}  // NOLINT: rebinding
    T *allocate(size_t n) {
        if (arena == nullptr) return std::allocator<T>().allocate(n);
        static_assert(alignof(T) <= kArenaAlign, "an arena piece is kArenaAlign-aligned");
        void *p = n <= SIZE_MAX / sizeof(T) ? arena_take(arena, n * sizeof(T)) : nullptr;
        if (p == nullptr) arena_exhausted();
        return static_cast<T *>(p);
    }
    void deallocate(T *p, size_t n) noexcept {
        if (arena == nullptr) std::allocator<T>().deallocate(p, n);
    }
    // A build that asks more than arcs_memory_bytes() counted: a bug in the SDK.
    [[noreturn]] static void arena_exhausted() {
#if defined(__cpp_exceptions)
        throw std::bad_alloc();
#else
        __builtin_trap();
#endif
    }
    friend bool operator==(const MapAllocator &a, const MapAllocator &b) { return a.arena == b.arena; }
    friend bool operator!=(const MapAllocator &a, const MapAllocator &b) { return a.arena != b.arena; }
};
template <typename T>
using Array = std::vector<T, MapAllocator<T>>;

struct Arc {
    int64_t arc_id;
    int64_t source_id;
    ut_trench trench;
    double coverage_left, coverage_right;
    double w_left_spread_m, w_right_spread_m, h_left_spread_m, h_right_spread_m;
    uint32_t first_vertex;  // vertices [first_vertex, first_vertex + num_vertices)
    uint32_t num_vertices;
    double length_m;  // sum of the segment chords
};

// A segment listed in one grid cell: which arc, and its first vertex (the second is the
// next one). Distances are computed at query time in the tangent plane at the query point
// from the vertices' ECEF coordinates, so an answer depends only on the arcs near the
// point, not on the grid's layout: a map of a region answers exactly as the whole map.
struct CellSegment {
    uint32_t arc;     // index into MapData::arcs
    uint32_t vertex;  // global index of the segment's first vertex
};

struct Grid {
    double lat0_deg = 0, lon0_deg = 0;  // south-west corner of cell (0, 0)
    double cell_lat_deg = 0, cell_lon_deg = 0;
    int nx = 0, ny = 0;  // cells along longitude / latitude
    Array<uint32_t> cell_start;  // CSR: segments of cell c are [cell_start[c], cell_start[c+1])
    Array<CellSegment> segments;
    Grid() = default;
    explicit Grid(Arena *a) : cell_start(MapAllocator<uint32_t>(a)), segments(MapAllocator<CellSegment>(a)) {}
};

// The box a map holds (ut_map_open_region): every arc whose vertices' bounding box meets it.
// whole: every arc of the source (ut_map_open, ut_map_from_arcs): no edge to report.
struct Region {
    bool whole = true;
    double min_lat_deg = -90, min_lon_deg = -180, max_lat_deg = 90, max_lon_deg = 180;
};

// Where one side of an arc opens onto a cross street (layout 1.2's ut_openings): the along-track
// interval of that side's facade line, metres from the arc's first vertex (may pass its ends).
struct Opening {
    uint32_t arc;  // index into MapData::arcs
    int32_t side;  // +1 left, -1 right
    double start_m, end_m;
};

// An opening is at most this wide and starts at most this far before its arc (and ends at most
// this far past the longest arc): a cross street's corridor, well above any street's width
// (the extractor's cast is 50 m).
inline constexpr double kMaxOpeningReach_m = 500.0;

inline bool opening_valid(const Opening &o) {
    return o.start_m < o.end_m && o.end_m - o.start_m <= kMaxOpeningReach_m && o.start_m >= -kMaxOpeningReach_m &&
           o.end_m <= kMaxArcLength_m + kMaxOpeningReach_m;
}

struct MapData {
    Array<Arc> arcs;
    Array<double> lat_rad, lon_rad;  // per vertex; released by build_index (not needed after)
    Array<double> ecef_m;            // per vertex, x y z on the ellipsoid
    Array<double> along_m;           // per vertex: distance from its arc's first vertex
    Array<double> chord_m;           // per vertex: length of the segment it starts (0 for the last)
    Grid grid;
    MapData() = default;
    // Every array cut from the arena (ut_map_from_arcs_in).
    explicit MapData(Arena *a)
        : arcs(MapAllocator<Arc>(a)), lat_rad(MapAllocator<double>(a)), lon_rad(MapAllocator<double>(a)),
          ecef_m(MapAllocator<double>(a)), along_m(MapAllocator<double>(a)), chord_m(MapAllocator<double>(a)),
          grid(a), openings(MapAllocator<Opening>(a)) {}
    ut_map_info info{};
    double lon_centre_deg = 0;
    Region region;
    // Sorted by arc (then side, left first, start, end): an arc's are found by binary search.
    // Empty for maps without the table and for ut_map_from_arcs(); a blob's are cut from its
    // arena (ut_map_from_blob_in).
    Array<Opening> openings;
};

// The range checks of one arc's attributes (schema/trench_map.sql), whatever its source.
bool arc_attributes_valid(const Arc &arc);

// Checks and appends one arc (attributes in `arc`, vertices as lon, lat pairs in degrees):
// consecutive repeats dropped, at least two distinct vertices, at most kMaxArcVertices, lon in
// [-180, 180], lat in [-90, 90], segment and length limits. UT_ERR_MAP_CORRUPT (nothing
// appended) or UT_ERR_OUT_OF_MEMORY (more than 2^31 vertices). map_arcs.cpp; for points of
// another form, append_points() in map_build.hpp (the same checks, the same arithmetic).
ut_status append_arc(Arc arc, const double *lon_lat_deg, size_t num_points, MapData *data);

// The vertices of the arcs read, as the file has them (longitude, latitude pairs in degrees,
// repeats included), for a writer that copies a map (map_blob_write.cpp): counts[i] pairs for
// data->arcs[i], in the order they were read.
struct SourceVertices {
    std::vector<double> lon_lat_deg;
    std::vector<uint32_t> counts;
};

// Reads and checks the file; fills everything but the grid. Allocates (open time only).
// With a region, only the arcs whose vertices' bounding box meets it (through the
// GeoPackage R-tree when the file has one), and data->region is set to it. With source,
// also the vertices as read.
ut_status read_map_file(const char *path, MapData *data, const Region *region = nullptr,
                        SourceVertices *source = nullptr);

// The openings of arc index `arc`: [*first, *first + *count) in data.openings. No allocation.
void arc_openings(const MapData &data, uint32_t arc, size_t *first, size_t *count);

// The openings of the map's arc that m was matched to (same arc_id and arc_length_m), into out;
// returns how many (0 when the map has no such arc, or no openings). No allocation.
size_t match_openings(const ut_map *map, const ut_match &m, ut_opening out[UT_MAX_OPENINGS_PER_ARC]);

// Heap the map's arrays hold, in bytes (their capacities).
size_t memory_bytes(const MapData &data);

// Builds vertices' derived arrays and the grid from data->arcs and the vertex coordinates.
// UT_ERR_OUT_OF_MEMORY when the grid would list 2^32 segments or more.
ut_status build_index(MapData *data);

// The grid of a map whose vertices span [min, max] (degrees): origin, cell sizes and counts.
void grid_layout(double min_lat_deg, double min_lon_deg, double max_lat_deg, double max_lon_deg, Grid *grid);
// How many cells the segment between two vertices (radians, and its chord) is listed in.
size_t segment_cell_count(const Grid &grid, double lat_a_rad, double lon_a_rad, double lat_b_rad, double lon_b_rad,
                          double chord_m);
// The chord between two ECEF points (x y z), as build_index computes it.
double chord_between(const double *a, const double *b);

// Best arcs near a point, into caller memory (see ut_map_candidates). No allocation.
ut_status query_candidates(const MapData &data, double lat_deg, double lon_deg, double heading_deg,
                           double max_distance_m, ut_match *matches, size_t capacity, size_t *count);

}  // namespace ut::map
