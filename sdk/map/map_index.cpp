// The grid index and the queries.
//
// The grid only finds the segments near a query; every distance is computed in the
// tangent plane at the query point, from the vertices' ECEF coordinates (segments are
// straight in ECEF, chords, which is also what they are in any local tangent plane). So
// an answer is a function of the query and of the arcs within reach alone: the grid's
// origin, cell size and layout never enter it, and a map opened for a region gives the
// whole map's answers bit for bit wherever its box holds the search disc.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <new>
#include <type_traits>

#include <Eigen/Dense>

#include "core/angles.hpp"
#include "core/geodesy.hpp"
#include "map/map_data.hpp"

namespace ut::map {
namespace {

constexpr double kCellTarget_m = 100.0;
constexpr double kMaxCells = 4.0e6;
// Lower bounds of the meridian and parallel radii of curvature: converting a metric
// reach into degrees with them over-covers, never under-covers.
constexpr double kMinMeridianRadius_m = kWgs84A_m * (1.0 - kWgs84E2);
constexpr double kMetresPerDegreeLat = kMinMeridianRadius_m * kRadPerDeg;

constexpr double kHeadingPenalty_m = 20.0;

inline double dot3(const double *a, const double *b) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

struct CellRange {
    int ix0, ix1, iy0, iy1;
    bool empty() const { return ix0 > ix1 || iy0 > iy1; }
};

// Cells overlapped by a lon/lat box; the box is clamped to the grid.
CellRange cells_of_box(const Grid &g, double lon_lo, double lon_hi, double lat_lo, double lat_hi) {
    const double fx0 = std::floor((lon_lo - g.lon0_deg) / g.cell_lon_deg);
    const double fx1 = std::floor((lon_hi - g.lon0_deg) / g.cell_lon_deg);
    const double fy0 = std::floor((lat_lo - g.lat0_deg) / g.cell_lat_deg);
    const double fy1 = std::floor((lat_hi - g.lat0_deg) / g.cell_lat_deg);
    // Compare in double first: a far query must not overflow the int conversion.
    if (!(fx1 >= 0 && fy1 >= 0 && fx0 < g.nx && fy0 < g.ny)) return {1, 0, 1, 0};
    return {static_cast<int>(std::max(fx0, 0.0)), static_cast<int>(std::min(fx1, g.nx - 1.0)),
            static_cast<int>(std::max(fy0, 0.0)), static_cast<int>(std::min(fy1, g.ny - 1.0))};
}

// The lon/lat box of a segment, padded for the chord's departure from the straight
// lon/lat line between its ends (a great circle bulges poleward by about
// L^2 tan(lat) / 8R) plus half a metre.
void segment_box(double lat_a_rad, double lon_a_rad, double lat_b_rad, double lon_b_rad, double length_m,
                 double *lon_lo, double *lon_hi, double *lat_lo, double *lat_hi) {
    const double lat_a = lat_a_rad * kDegPerRad, lat_b = lat_b_rad * kDegPerRad;
    const double lon_a = lon_a_rad * kDegPerRad, lon_b = lon_b_rad * kDegPerRad;
    const double lat_max_rad = std::min(std::max(std::fabs(lat_a), std::fabs(lat_b)), 89.5) * kRadPerDeg;
    const double pad_m =
        0.5 + length_m * length_m * (1.0 + std::tan(lat_max_rad)) / (8.0 * kMinMeridianRadius_m);
    const double pad_lat_deg = pad_m / kMetresPerDegreeLat;
    const double cos_lat = std::max(std::cos(lat_max_rad + pad_lat_deg * kRadPerDeg), 1e-6);
    const double pad_lon_deg = pad_m / (kWgs84A_m * cos_lat * kRadPerDeg);
    *lon_lo = std::min(lon_a, lon_b) - pad_lon_deg;
    *lon_hi = std::max(lon_a, lon_b) + pad_lon_deg;
    *lat_lo = std::min(lat_a, lat_b) - pad_lat_deg;
    *lat_hi = std::max(lat_a, lat_b) + pad_lat_deg;
}

CellRange segment_cells(const Grid &g, double lat_a_rad, double lon_a_rad, double lat_b_rad, double lon_b_rad,
                        double chord_m) {
    double lon_lo, lon_hi, lat_lo, lat_hi;
    segment_box(lat_a_rad, lon_a_rad, lat_b_rad, lon_b_rad, chord_m, &lon_lo, &lon_hi, &lat_lo, &lat_hi);
    return cells_of_box(g, lon_lo, lon_hi, lat_lo, lat_hi);
}

// Two passes (count, then fill) so that every cell's segments are contiguous; the counts
// go into cell_start itself (no other array), which the fill then advances as cursors.
ut_status build_grid(MapData *d) {
    Grid &g = d->grid;
    const ut_map_info &info = d->info;
    grid_layout(info.min_lat_deg, info.min_lon_deg, info.max_lat_deg, info.max_lon_deg, &g);
    const size_t num_cells = static_cast<size_t>(g.nx) * static_cast<size_t>(g.ny);
    g.cell_start.assign(num_cells + 1, 0);
    size_t total = 0;
    for (int pass = 0; pass < 2; ++pass) {
        if (pass == 1) {
            // cell_start[c + 1] holds cell c's count: make it the start of cell c + 1 ...
            for (size_t c = 0; c < num_cells; ++c) g.cell_start[c + 1] += g.cell_start[c];
            g.segments.resize(total);
            // ... then cell c's start, for the fill to advance (cell_start[c] ends at c + 1's).
            for (size_t c = num_cells; c > 0; --c) g.cell_start[c] = g.cell_start[c - 1];
            g.cell_start[0] = 0;
        }
        for (uint32_t a = 0; a < d->arcs.size(); ++a) {
            const Arc &arc = d->arcs[a];
            for (uint32_t v = arc.first_vertex; v + 1 < arc.first_vertex + arc.num_vertices; ++v) {
                const CellRange r = segment_cells(g, d->lat_rad[v], d->lon_rad[v], d->lat_rad[v + 1],
                                                  d->lon_rad[v + 1], d->chord_m[v]);
                for (int iy = r.iy0; iy <= r.iy1; ++iy)
                    for (int ix = r.ix0; ix <= r.ix1; ++ix) {
                        const size_t cell = static_cast<size_t>(iy) * g.nx + ix;
                        if (pass == 0) {
                            ++g.cell_start[cell + 1];
                            if (++total >= UINT32_MAX) return UT_ERR_OUT_OF_MEMORY;
                            continue;
                        }
                        CellSegment s{};
                        s.arc = a;
                        s.vertex = v;
                        g.segments[g.cell_start[cell + 1]++] = s;
                    }
            }
        }
    }
    return UT_OK;
}

// One arc among the best so far: where on it the query came nearest, and its score.
struct Candidate {
    double score;
    int64_t arc_id;         // the arc's id, the first tie-break
    uint32_t arc_index;     // into MapData::arcs
    uint32_t vertex_index;  // first vertex of the nearest segment, the second tie-break
    double t;               // the nearest point's position on that segment, [0, 1]
    double distance_m;
    double side;            // > 0: the query is left of the segment, < 0 right, 0 on its line
};

// Strict total order, so that the answer does not depend on the order cells are visited.
inline bool better(const Candidate &a, const Candidate &b) {
    if (a.score != b.score) return a.score < b.score;
    if (a.arc_id != b.arc_id) return a.arc_id < b.arc_id;
    return a.vertex_index < b.vertex_index;
}

// The best arcs so far, one entry per arc, sorted best first. The candidates live in the
// caller's ut_match array, one in each slot (a query allocates nothing), until finish()
// turns each into the answer in its own slot. Exact with bounded memory because an arc's
// score is the minimum over its segments: an evicted arc scored no better than the list's
// worst, which only improves.
static_assert(sizeof(Candidate) <= sizeof(ut_match) && alignof(Candidate) <= alignof(ut_match),
              "a candidate must fit in the ut_match slot it borrows");
static_assert(std::is_trivially_copyable_v<Candidate> && std::is_trivially_destructible_v<ut_match>,
              "the slots are reused as raw storage");

class TopArcs {
  public:
    TopArcs(ut_match *slots, size_t capacity) : slots_(slots), capacity_(capacity) {}

    size_t size() const { return size_; }
    bool full() const { return size_ == capacity_; }
    double worst_score() const { return at(size_ - 1).score; }
    const Candidate &at(size_t i) const {
        return *std::launder(reinterpret_cast<const Candidate *>(&slots_[i]));
    }

    void offer(const MapData &d, uint32_t arc, uint32_t vertex, double t, double distance_m, double side,
               double score) {
        const Candidate c{score, d.arcs[arc].arc_id, arc, vertex, t, distance_m, side};
        if (full() && !better(c, at(size_ - 1))) return;
        size_t existing = size_;
        for (size_t i = 0; i < size_; ++i)
            if (at(i).arc_index == arc) {
                existing = i;
                break;
            }
        size_t end;  // entries [pos, end) shift right by one
        if (existing < size_) {
            if (!better(c, at(existing))) return;
            end = existing;
        } else if (full()) {
            end = size_ - 1;
        } else {
            end = size_++;
            ::new (static_cast<void *>(&slots_[end])) Candidate(c);  // the slot now holds a candidate
        }
        size_t pos = end;
        while (pos > 0 && better(c, at(pos - 1))) --pos;
        for (size_t i = end; i > pos; --i) slot(i) = at(i - 1);
        slot(pos) = c;
    }

  private:
    Candidate &slot(size_t i) { return *std::launder(reinterpret_cast<Candidate *>(&slots_[i])); }

    ut_match *slots_;
    size_t capacity_;
    size_t size_ = 0;
};

// The street azimuth is taken in the tangent plane at the query point, where the receiver
// and its satellites' azimuths are (and where the heading is given), not at the matched
// point: the two differ by the meridian convergence, about 1e-3 deg over 50 m at 60 deg N.
ut_match finish(const MapData &d, const Eigen::Matrix3d &query_enu, bool has_heading, double heading_deg,
                const Candidate &c) {
    const Arc &arc = d.arcs[c.arc_index];
    const uint32_t v = c.vertex_index;
    const double t = c.t;
    const double side = c.side;
    const double score = c.score;
    const double distance_m = c.distance_m;

    const double *p0 = &d.ecef_m[3 * static_cast<size_t>(v)];
    const Eigen::Vector3d a(p0[0], p0[1], p0[2]);
    const Eigen::Vector3d b(p0[3], p0[4], p0[5]);
    const Geodetic matched = ecef_to_geodetic(a + t * (b - a));
    const Eigen::Vector3d dir = query_enu * (b - a);
    const double azimuth_deg = wrap_360_deg(std::atan2(dir.x(), dir.y()) * kDegPerRad);

    ut_match out{};
    out.arc_id = arc.arc_id;
    out.source_id = arc.source_id;
    out.trench = arc.trench;
    out.street_azimuth_deg = azimuth_deg;
    out.along_track_m = d.along_m[v] + t * d.chord_m[v];
    out.arc_length_m = arc.length_m;
    out.lateral_offset_m = side > 0 ? distance_m : (side < 0 ? -distance_m : 0.0);
    out.distance_m = distance_m;
    out.matched_lat_deg = matched.lat_rad * kDegPerRad;
    out.matched_lon_deg = matched.lon_rad * kDegPerRad;
    out.heading_difference_deg =
        has_heading ? std::fabs(std::remainder(heading_deg - azimuth_deg, 180.0)) : std::nan("");
    out.score = score;
    out.coverage_left = arc.coverage_left;
    out.coverage_right = arc.coverage_right;
    out.w_left_spread_m = arc.w_left_spread_m;
    out.w_right_spread_m = arc.w_right_spread_m;
    out.h_left_spread_m = arc.h_left_spread_m;
    out.h_right_spread_m = arc.h_right_spread_m;
    return out;
}

}  // namespace

void grid_layout(double min_lat_deg, double min_lon_deg, double max_lat_deg, double max_lon_deg, Grid *grid) {
    Grid &g = *grid;
    const double mid_lat_rad = 0.5 * (min_lat_deg + max_lat_deg) * kRadPerDeg;
    const double cos_mid = std::max(std::cos(mid_lat_rad), 0.01);
    double cell_m = kCellTarget_m;
    for (;;) {
        g.cell_lat_deg = cell_m / kMetresPerDegreeLat;
        g.cell_lon_deg = g.cell_lat_deg / cos_mid;
        // One cell of margin on each side for the segment pads.
        g.lat0_deg = min_lat_deg - g.cell_lat_deg;
        g.lon0_deg = min_lon_deg - g.cell_lon_deg;
        const double nx = std::floor((max_lon_deg - g.lon0_deg) / g.cell_lon_deg) + 2.0;
        const double ny = std::floor((max_lat_deg - g.lat0_deg) / g.cell_lat_deg) + 2.0;
        if (nx * ny <= kMaxCells) {
            g.nx = static_cast<int>(nx);
            g.ny = static_cast<int>(ny);
            return;
        }
        // A map too large for the target cell: coarser cells (and so larger tiles).
        cell_m *= std::sqrt(nx * ny / kMaxCells) * 1.01;
    }
}

size_t segment_cell_count(const Grid &grid, double lat_a_rad, double lon_a_rad, double lat_b_rad, double lon_b_rad,
                          double chord_m) {
    const CellRange r = segment_cells(grid, lat_a_rad, lon_a_rad, lat_b_rad, lon_b_rad, chord_m);
    if (r.empty()) return 0;
    return static_cast<size_t>(r.ix1 - r.ix0 + 1) * static_cast<size_t>(r.iy1 - r.iy0 + 1);
}

double chord_between(const double *p, const double *q) {
    return std::sqrt((q[0] - p[0]) * (q[0] - p[0]) + (q[1] - p[1]) * (q[1] - p[1]) + (q[2] - p[2]) * (q[2] - p[2]));
}

ut_status build_index(MapData *d) {
    const size_t nv = d->lat_rad.size();
    d->ecef_m.resize(3 * nv);
    d->along_m.assign(nv, 0.0);
    d->chord_m.assign(nv, 0.0);
    for (size_t i = 0; i < nv; ++i) {
        const Eigen::Vector3d e = geodetic_to_ecef({d->lat_rad[i], d->lon_rad[i], 0.0});
        for (int k = 0; k < 3; ++k) d->ecef_m[3 * i + k] = e[k];
    }
    ut_map_info &info = d->info;
    info.num_arcs = static_cast<int64_t>(d->arcs.size());
    info.min_lat_deg = info.min_lon_deg = HUGE_VAL;
    info.max_lat_deg = info.max_lon_deg = -HUGE_VAL;
    for (Arc &arc : d->arcs) {
        double along = 0.0;
        const uint32_t end = arc.first_vertex + arc.num_vertices;
        for (uint32_t v = arc.first_vertex; v < end; ++v) {
            d->along_m[v] = along;
            if (v + 1 < end) {
                const double *p = &d->ecef_m[3 * static_cast<size_t>(v)];
                d->chord_m[v] = chord_between(p, p + 3);
                along += d->chord_m[v];
            }
            info.min_lat_deg = std::min(info.min_lat_deg, d->lat_rad[v] * kDegPerRad);
            info.max_lat_deg = std::max(info.max_lat_deg, d->lat_rad[v] * kDegPerRad);
            info.min_lon_deg = std::min(info.min_lon_deg, d->lon_rad[v] * kDegPerRad);
            info.max_lon_deg = std::max(info.max_lon_deg, d->lon_rad[v] * kDegPerRad);
        }
        arc.length_m = along;
    }
    d->lon_centre_deg = 0.5 * (info.min_lon_deg + info.max_lon_deg);
    const ut_status s = build_grid(d);
    // The geodetic vertices served the bounding boxes; queries need only the ECEF ones (in an
    // arena their bytes stay taken: arcs_memory_bytes() counts them).
    Array<double>(d->lat_rad.get_allocator()).swap(d->lat_rad);
    Array<double>(d->lon_rad.get_allocator()).swap(d->lon_rad);
    return s;
}

size_t memory_bytes(const MapData &d) {
    auto bytes = [](const auto &v) { return v.capacity() * sizeof(v[0]); };
    return bytes(d.arcs) + bytes(d.lat_rad) + bytes(d.lon_rad) + bytes(d.ecef_m) + bytes(d.along_m) +
           bytes(d.chord_m) + bytes(d.grid.cell_start) + bytes(d.grid.segments) + bytes(d.openings);
}

ut_status query_candidates(const MapData &d, double lat_deg, double lon_deg, double heading_deg,
                           double max_distance_m, ut_match *matches, size_t capacity, size_t *count) {
    if (count == nullptr || (matches == nullptr && capacity > 0)) return UT_ERR_NULL_ARGUMENT;
    if (!std::isfinite(lat_deg) || !std::isfinite(lon_deg) || !std::isfinite(max_distance_m) ||
        std::isinf(heading_deg))
        return UT_ERR_NOT_FINITE;
    if (lat_deg < -90.0 || lat_deg > 90.0) return UT_ERR_LATITUDE_OUT_OF_RANGE;
    if (max_distance_m <= 0.0) return UT_ERR_DISTANCE_NOT_POSITIVE;

    const Grid &g = d.grid;
    // Any finite longitude: bring it next to the map (unchanged when it already is, so that
    // two maps of different extents see the same point).
    const double lon_near_deg = std::fabs(lon_deg - d.lon_centre_deg) <= 180.0
                                    ? lon_deg
                                    : d.lon_centre_deg + std::remainder(lon_deg - d.lon_centre_deg, 360.0);
    const double lat_rad = lat_deg * kRadPerDeg, lon_rad = lon_near_deg * kRadPerDeg;
    const Eigen::Vector3d q = geodetic_to_ecef({lat_rad, lon_rad, 0.0});
    const Eigen::Matrix3d query_enu = ecef_to_enu_rotation(lat_rad, lon_rad);
    const double east[3] = {query_enu(0, 0), query_enu(0, 1), query_enu(0, 2)};
    const double north[3] = {query_enu(1, 0), query_enu(1, 1), query_enu(1, 2)};
    const bool has_heading = !std::isnan(heading_deg);
    double hx = 0, hy = 0;  // the heading's unit vector, east and north
    if (has_heading) sincos_deg(heading_deg, &hx, &hy);

    // Search box: the reach converted with the smallest radii of curvature (and a
    // margin for tangent-plane vs surface distance) covers every point within reach.
    const double reach_m = max_distance_m * 1.001 + 1.0;
    const double reach_lat_deg = reach_m / kMetresPerDegreeLat;
    const double far_lat_rad = std::min(std::fabs(lat_deg) + reach_lat_deg, 90.0) * kRadPerDeg;
    const double cos_far = std::cos(far_lat_rad);
    double lon_lo = g.lon0_deg, lon_hi = g.lon0_deg + g.nx * g.cell_lon_deg;
    bool every_longitude = true;
    if (cos_far > 1e-9) {
        const double reach_lon_deg = reach_m / (kWgs84A_m * cos_far * kRadPerDeg);
        if (reach_lon_deg < 180.0) {
            lon_lo = lon_near_deg - reach_lon_deg;
            lon_hi = lon_near_deg + reach_lon_deg;
            every_longitude = false;
        }
    }
    // A map of a region answers only where the search box lies within its box: beyond it an
    // arc that was not loaded could be nearer.
    if (!d.region.whole) {
        const Region &r = d.region;
        if (every_longitude || lat_deg - reach_lat_deg < r.min_lat_deg || lat_deg + reach_lat_deg > r.max_lat_deg ||
            lon_lo < r.min_lon_deg || lon_hi > r.max_lon_deg) {
            *count = 0;
            return UT_ERR_MAP_OUTSIDE_REGION;
        }
    }
    const CellRange range = cells_of_box(g, lon_lo, lon_hi, lat_deg - reach_lat_deg, lat_deg + reach_lat_deg);

    TopArcs top(matches, capacity);
    bool found = false;
    const double max_d2 = max_distance_m * max_distance_m;
    for (int iy = range.iy0; iy <= range.iy1 && !range.empty(); ++iy) {
        for (int ix = range.ix0; ix <= range.ix1; ++ix) {
            const size_t cell = static_cast<size_t>(iy) * g.nx + ix;
            for (uint32_t k = g.cell_start[cell]; k < g.cell_start[cell + 1]; ++k) {
                const CellSegment &s = g.segments[k];
                // The segment in the query's tangent plane, the query at the origin.
                const double *p = &d.ecef_m[3 * static_cast<size_t>(s.vertex)];
                const double rel0[3] = {p[0] - q.x(), p[1] - q.y(), p[2] - q.z()};
                const double rel1[3] = {p[3] - q.x(), p[4] - q.y(), p[5] - q.z()};
                const double ax = dot3(east, rel0), ay = dot3(north, rel0);
                const double dx = dot3(east, rel1) - ax, dy = dot3(north, rel1) - ay;
                const double wx = -ax, wy = -ay;
                const double len2 = dx * dx + dy * dy;
                const double t = len2 > 0 ? std::clamp((wx * dx + wy * dy) / len2, 0.0, 1.0) : 0.0;
                const double ex = wx - t * dx, ey = wy - t * dy;
                const double d2 = ex * ex + ey * ey;
                if (d2 > max_d2) continue;
                found = true;
                if (capacity == 0) continue;
                // The score is at least the distance, so a far segment cannot improve a full list.
                if (top.full() && d2 > top.worst_score() * top.worst_score()) continue;
                const double distance_m = std::sqrt(d2);
                const double penalty_m =
                    has_heading && len2 > 0 ? kHeadingPenalty_m * std::fabs(hx * dy - hy * dx) / std::sqrt(len2)
                                            : 0.0;
                const double side = dx * wy - dy * wx;
                top.offer(d, s.arc, s.vertex, t, distance_m, side, distance_m + penalty_m);
            }
        }
    }
    if (!found) {
        *count = 0;
        return UT_ERR_MAP_NO_ARC_NEAR;
    }
    // Each slot's candidate is read whole before its answer is written over it.
    for (size_t i = 0; i < top.size(); ++i) {
        const Candidate c = top.at(i);
        ::new (static_cast<void *>(&matches[i])) ut_match(finish(d, query_enu, has_heading, heading_deg, c));
    }
    *count = top.size();
    return UT_OK;
}

}  // namespace ut::map
