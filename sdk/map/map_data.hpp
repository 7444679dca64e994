// In-memory trench map: arcs, vertices and a uniform grid over segments, built once at
// ut_map_open() and immutable afterwards (so queries are thread-safe and allocation-free).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "urbantrench/ut.h"

namespace ut::map {

// Limits on one arc (documented at ut_map_open). A segment is copied into every grid cell
// of its bounding box, so its length bounds its cells and the arc's length their sum:
// an arc at these limits costs at most about 1 MB to index, a real street arc a few kB.
inline constexpr uint32_t kMaxArcVertices = 10000;   // OSM allows 2000 nodes per way
inline constexpr double kMaxSegmentLength_m = 5000.0;  // chord between two vertices
inline constexpr double kMaxArcLength_m = 50000.0;    // sum of the chords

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
    std::vector<uint32_t> cell_start;  // CSR: segments of cell c are [cell_start[c], cell_start[c+1])
    std::vector<CellSegment> segments;
};

// The box a map holds (ut_map_open_region): every arc whose vertices' bounding box meets it.
// whole: every arc of the source (ut_map_open, ut_map_from_arcs): no edge to report.
struct Region {
    bool whole = true;
    double min_lat_deg = -90, min_lon_deg = -180, max_lat_deg = 90, max_lon_deg = 180;
};

struct MapData {
    std::vector<Arc> arcs;
    std::vector<double> lat_rad, lon_rad;  // per vertex; released by build_index (not needed after)
    std::vector<double> ecef_m;            // per vertex, x y z on the ellipsoid
    std::vector<double> along_m;           // per vertex: distance from its arc's first vertex
    std::vector<double> chord_m;           // per vertex: length of the segment it starts (0 for the last)
    Grid grid;
    ut_map_info info{};
    double lon_centre_deg = 0;
    Region region;
};

// The range checks of one arc's attributes (schema/trench_map.sql), whatever its source.
bool arc_attributes_valid(const Arc &arc);

// Checks and appends one arc (attributes in `arc`, vertices as lon, lat pairs in degrees):
// consecutive repeats dropped, at least two distinct vertices, at most kMaxArcVertices, lon in
// [-180, 180], lat in [-90, 90], segment and length limits. UT_ERR_MAP_CORRUPT (nothing
// appended) or UT_ERR_OUT_OF_MEMORY (more than 2^31 vertices). map_arcs.cpp.
ut_status append_arc(Arc arc, const double *lon_lat_deg, size_t num_points, MapData *data);

// Reads and checks the file; fills everything but the grid. Allocates (open time only).
// With a region, only the arcs whose vertices' bounding box meets it (through the
// GeoPackage R-tree when the file has one), and data->region is set to it.
ut_status read_map_file(const char *path, MapData *data, const Region *region = nullptr);

// Heap the map's arrays hold, in bytes (their capacities).
size_t memory_bytes(const MapData &data);

// Builds vertices' derived arrays and the grid from data->arcs and the vertex coordinates.
void build_index(MapData *data);

// Best arcs near a point, into caller memory (see ut_map_candidates). No allocation.
ut_status query_candidates(const MapData &data, double lat_deg, double lon_deg, double heading_deg,
                           double max_distance_m, ut_match *matches, size_t capacity, size_t *count);

}  // namespace ut::map
