// Input sanity: on-Earth test, great-circle distance, the bulk of the vertices.
#include "validate.hpp"

#include <algorithm>
#include <cmath>

#include "urbantrench/extract/layers.hpp"

namespace ut {
namespace extract {

namespace {

constexpr double kPi = 3.14159265358979323846;

double rad(double deg) {
    return deg * kPi / 180.0;
}

// Wraps an angle to [-180, 180).
double wrap_deg(double deg) {
    double w = std::fmod(deg + 180.0, 360.0);
    if (w < 0) w += 360.0;
    return w - 180.0;
}

double median_in_place(std::vector<double> &v) {
    const size_t mid = v.size() / 2;
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
    double m = v[mid];
    if (v.size() % 2 == 0)
        m = 0.5 * (m + *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid)));
    return m;
}

}  // namespace

bool on_earth(double lon_deg, double lat_deg) {
    return std::isfinite(lon_deg) && std::isfinite(lat_deg) && std::fabs(lat_deg) <= 90.0 &&
           std::fabs(lon_deg) <= 180.0;
}

double great_circle_m(const LonLat &a, const LonLat &b) {
    const double dlat = rad(b.lat_deg - a.lat_deg), dlon = rad(b.lon_deg - a.lon_deg);
    const double s = std::sin(0.5 * dlat) * std::sin(0.5 * dlat) +
                     std::cos(rad(a.lat_deg)) * std::cos(rad(b.lat_deg)) * std::sin(0.5 * dlon) *
                         std::sin(0.5 * dlon);
    return 2.0 * kEarthRadiusM * std::asin(std::min(1.0, std::sqrt(s)));
}

BulkExtent bulk_extent(const std::vector<LonLat> &points) {
    if (points.empty()) throw Error("no vertex on the Earth to place the map");
    const double lon0 = points.front().lon_deg;
    std::vector<double> dlon, lat;
    dlon.reserve(points.size());
    lat.reserve(points.size());
    for (const LonLat &p : points) {
        dlon.push_back(wrap_deg(p.lon_deg - lon0));
        lat.push_back(p.lat_deg);
    }
    BulkExtent out;
    out.points = points.size();
    out.centre.lon_deg = wrap_deg(lon0 + median_in_place(dlon));
    out.centre.lat_deg = median_in_place(lat);
    std::vector<double> dist;
    dist.reserve(points.size());
    for (const LonLat &p : points) dist.push_back(great_circle_m(out.centre, p));
    std::vector<double> scratch = dist;
    out.median_distance_m = median_in_place(scratch);
    out.far_limit_m = std::max(kMinFarLimitM, kFarFactor * out.median_distance_m);
    std::vector<double> near;
    near.reserve(dist.size());
    for (double d : dist)
        if (d <= out.far_limit_m) near.push_back(d);
    // The median point is always near, so near is not empty.
    const size_t k = std::min(near.size() - 1,
                              static_cast<size_t>(std::ceil(kBulkShare * static_cast<double>(near.size()))) - 1);
    std::nth_element(near.begin(), near.begin() + static_cast<std::ptrdiff_t>(k), near.end());
    out.bulk_radius_m = near[k];
    return out;
}

}  // namespace extract
}  // namespace ut
