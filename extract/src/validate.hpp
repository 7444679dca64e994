// Input sanity before any work: which vertices lie on the Earth, where the bulk of the
// data is, and how far from it a vertex may be and still belong to the map.
//
// The metric CRS is chosen from the centre of the bulk, not from the min/max extent:
// one stray vertex (a typo, a null island, a coordinate off the Earth) must not move
// the UTM zone, and it is counted and dropped instead of silently bending a road.
#pragma once

#include <cstddef>
#include <vector>

namespace ut {
namespace extract {

struct LonLat {
    double lon_deg = 0.0;
    double lat_deg = 0.0;
};

// Mean Earth radius (IUGG R1), for distances that only need to be right to ~0.5 %.
constexpr double kEarthRadiusM = 6371008.8;
// A vertex farther than this from the centre of the bulk is not part of the data; the
// limit grows with the data (kFarFactor times the median distance from the centre, which
// strays cannot move while they are fewer than half) but never goes below this.
constexpr double kMinFarLimitM = 100e3;
constexpr double kFarFactor = 10.0;
// A UTM zone chosen at the centre keeps the scale error below ~0.3 % within this radius;
// a wider bulk is refused (the input should be clipped to a city or a region).
constexpr double kMaxBulkRadiusM = 500e3;
// The share of the vertices within the far limit that sets the bulk radius.
constexpr double kBulkShare = 0.9;

// True for finite coordinates with |lat| <= 90 deg and |lon| <= 180 deg.
bool on_earth(double lon_deg, double lat_deg);

// Great-circle distance on the mean sphere (haversine).
double great_circle_m(const LonLat &a, const LonLat &b);

struct BulkExtent {
    LonLat centre;                   // median longitude and median latitude
    double median_distance_m = 0.0;  // median distance of the points from the centre
    double far_limit_m = 0.0;        // max(kMinFarLimitM, kFarFactor * median_distance_m)
    double bulk_radius_m = 0.0;      // kBulkShare of the points within the far limit lie within it
    size_t points = 0;
};

// The bulk of a non-empty set of on-Earth points (Error if empty). Longitudes are taken
// relative to the first point so that data across the antimeridian has a sensible median.
BulkExtent bulk_extent(const std::vector<LonLat> &points);

}  // namespace extract
}  // namespace ut
