// The checks and the copy every arc goes through, whichever source it comes from: the
// GeoPackage reader (map_reader.cpp), the caller's own arcs (ut_map_from_arcs) and a blob
// (ut_map_from_blob; the last two through map_build.hpp's templates directly). No SQLite,
// so that a build without the GeoPackage reader (firmware) keeps the same map.
#include <cmath>
#include <cstdint>

#include "map/map_build.hpp"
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

ut_status append_arc(Arc arc, const double *lon_lat_deg, size_t num_points, MapData *data) {
    return append_points(arc, LonLatPairs{lon_lat_deg}, num_points, data);
}

}  // namespace ut::map
