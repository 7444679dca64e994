// The checks and the copy every arc goes through, whichever source it comes from: the
// GeoPackage reader (map_reader.cpp) and the caller's own arcs (ut_map_from_arcs). No SQLite,
// so that a build without the GeoPackage reader (firmware) keeps the same map.
#include <cmath>
#include <cstdint>

#include <Eigen/Core>

#include "core/angles.hpp"
#include "core/geodesy.hpp"
#include "map/map_data.hpp"

namespace ut::map {

bool arc_attributes_valid(const Arc &a) {
    const ut_trench &t = a.trench;
    if (!(t.w_left_m > 0 && t.w_right_m > 0 && t.h_left_m >= 0 && t.h_right_m >= 0)) return false;
    if (!(std::isfinite(t.w_left_m) && std::isfinite(t.w_right_m) && std::isfinite(t.h_left_m) &&
          std::isfinite(t.h_right_m)))
        return false;
    if (!(a.coverage_left >= 0 && a.coverage_left <= 1 && a.coverage_right >= 0 && a.coverage_right <= 1))
        return false;
    const double spreads[] = {a.w_left_spread_m, a.w_right_spread_m, a.h_left_spread_m, a.h_right_spread_m};
    for (double s : spreads)
        if (!(s >= 0 && std::isfinite(s))) return false;
    return true;
}

ut_status walk_arc_points(const double *lon_lat_deg, size_t num_points, void (*keep)(void *, double, double),
                          void *context, uint32_t *kept) {
    *kept = 0;
    if (num_points > kMaxArcVertices) return UT_ERR_MAP_CORRUPT;
    for (size_t i = 0; i < num_points; ++i) {
        const double lon = lon_lat_deg[2 * i], lat = lon_lat_deg[2 * i + 1];
        if (!(lon >= -180.0 && lon <= 180.0 && lat >= -90.0 && lat <= 90.0)) return UT_ERR_MAP_CORRUPT;
    }
    // The index copies a segment into every grid cell of its bounding box, so the
    // segment and arc limits are what bound one arc's share of memory and open time.
    Eigen::Vector3d previous_ecef_m = Eigen::Vector3d::Zero();
    double arc_length_m = 0.0;
    uint32_t count = 0;
    for (size_t i = 0; i < num_points; ++i) {
        const double lon = lon_lat_deg[2 * i], lat = lon_lat_deg[2 * i + 1];
        // Repeated vertices make zero-length segments with no direction: drop them.
        if (i > 0 && lon == lon_lat_deg[2 * i - 2] && lat == lon_lat_deg[2 * i - 1]) continue;
        const Eigen::Vector3d ecef_m = geodetic_to_ecef({lat * kRadPerDeg, lon * kRadPerDeg, 0.0});
        if (i > 0) {
            const double chord_m = (ecef_m - previous_ecef_m).norm();
            arc_length_m += chord_m;
            if (chord_m > kMaxSegmentLength_m || arc_length_m > kMaxArcLength_m) return UT_ERR_MAP_CORRUPT;
        }
        previous_ecef_m = ecef_m;
        keep(context, lat * kRadPerDeg, lon * kRadPerDeg);
        ++count;
    }
    *kept = count;
    return count < 2 ? UT_ERR_MAP_CORRUPT : UT_OK;
}

ut_status append_arc(Arc arc, const double *lon_lat_deg, size_t num_points, MapData *data) {
    if (!arc_attributes_valid(arc)) return UT_ERR_MAP_CORRUPT;
    if (num_points > kMaxArcVertices) return UT_ERR_MAP_CORRUPT;
    if (data->lat_rad.size() + num_points > UINT32_MAX / 2) return UT_ERR_OUT_OF_MEMORY;
    arc.first_vertex = static_cast<uint32_t>(data->lat_rad.size());
    uint32_t kept = 0;
    const ut_status s = walk_arc_points(
        lon_lat_deg, num_points,
        [](void *context, double lat_rad, double lon_rad) {
            MapData *d = static_cast<MapData *>(context);
            d->lat_rad.push_back(lat_rad);
            d->lon_rad.push_back(lon_rad);
        },
        data, &kept);
    if (s != UT_OK) {
        data->lat_rad.resize(arc.first_vertex);
        data->lon_rad.resize(arc.first_vertex);
        return s;
    }
    arc.num_vertices = kept;
    data->arcs.push_back(arc);
    return UT_OK;
}

}  // namespace ut::map
