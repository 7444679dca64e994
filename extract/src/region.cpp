// Regions of a tiled extraction: XYZ web-mercator tiles and lon/lat boxes.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "urbantrench/extract/extract.hpp"
#include "geometry.hpp"

namespace ut {
namespace extract {

namespace {

constexpr double kPi = 3.14159265358979323846;
// Web mercator stops at +-85.0511 deg, where the square grid ends.
constexpr double kMaxMercatorLatDeg = 85.05112877980659;

bool parse_number(const std::string &s, double &v) {
    if (s.empty()) return false;
    char *end = nullptr;
    v = std::strtod(s.c_str(), &end);
    return end == s.c_str() + s.size() && std::isfinite(v);
}

bool parse_whole(const std::string &s, long &v) {
    if (s.empty() || s.size() > 9) return false;
    for (char c : s)
        if (c < '0' || c > '9') return false;
    v = std::strtol(s.c_str(), nullptr, 10);
    return true;
}

std::vector<std::string> split(const std::string &s, char sep) {
    std::vector<std::string> out;
    size_t start = 0;
    for (;;) {
        const size_t at = s.find(sep, start);
        out.push_back(s.substr(start, at == std::string::npos ? std::string::npos : at - start));
        if (at == std::string::npos) return out;
        start = at + 1;
    }
}

double tile_lon_deg(long x, int zoom) {
    return static_cast<double>(x) / std::ldexp(1.0, zoom) * 360.0 - 180.0;
}

double tile_lat_deg(long y, int zoom) {
    const double n = kPi * (1.0 - 2.0 * static_cast<double>(y) / std::ldexp(1.0, zoom));
    return std::atan(std::sinh(n)) * 180.0 / kPi;
}

bool fail(std::string *why, const std::string &msg) {
    if (why) *why = msg;
    return false;
}

}  // namespace

void tile_of(double lon_deg, double lat_deg, int zoom, long &x, long &y) {
    const double n = std::ldexp(1.0, zoom);
    const double lat = std::max(-kMaxMercatorLatDeg, std::min(kMaxMercatorLatDeg, lat_deg)) * kPi / 180.0;
    const double fx = (lon_deg + 180.0) / 360.0 * n;
    const double fy = (1.0 - std::asinh(std::tan(lat)) / kPi) / 2.0 * n;
    const long last = static_cast<long>(n) - 1;
    x = std::max(0L, std::min(last, static_cast<long>(std::floor(fx))));
    y = std::max(0L, std::min(last, static_cast<long>(std::floor(fy))));
}

bool tile_region(int zoom, long x, long y, Region &out, std::string *why) {
    if (zoom < 0 || zoom > kMaxTileZoom)
        return fail(why,
                    "tile zoom " + std::to_string(zoom) + " is outside 0.." + std::to_string(kMaxTileZoom));
    const long n = 1L << zoom;
    if (x < 0 || x >= n || y < 0 || y >= n)
        return fail(why, "tile " + std::to_string(zoom) + "/" + std::to_string(x) + "/" + std::to_string(y) +
                             " is off the grid (x and y in 0.." + std::to_string(n - 1) + " at zoom " +
                             std::to_string(zoom) + ")");
    const double halo = out.halo_m;
    out = Region{};
    out.halo_m = halo;
    out.zoom = zoom;
    out.x = x;
    out.y = y;
    out.min_lon_deg = tile_lon_deg(x, zoom);
    out.max_lon_deg = tile_lon_deg(x + 1, zoom);
    out.max_lat_deg = tile_lat_deg(y, zoom);  // y grows southwards
    out.min_lat_deg = tile_lat_deg(y + 1, zoom);
    return true;
}

bool parse_tile(const std::string &text, Region &out, std::string *why) {
    const std::vector<std::string> parts = split(text, '/');
    long z = 0, x = 0, y = 0;
    if (parts.size() != 3 || !parse_whole(parts[0], z) || !parse_whole(parts[1], x) ||
        !parse_whole(parts[2], y))
        return fail(why, "--tile needs Z/X/Y (whole numbers, e.g. 14/9345/4742), not '" + text + "'");
    return tile_region(static_cast<int>(z), x, y, out, why);
}

bool parse_bbox(const std::string &text, Region &out, std::string *why) {
    const std::vector<std::string> parts = split(text, ',');
    double v[4];
    if (parts.size() != 4)
        return fail(why, "--bbox needs minlon,minlat,maxlon,maxlat in degrees, not '" + text + "'");
    for (int i = 0; i < 4; ++i)
        if (!parse_number(parts[static_cast<size_t>(i)], v[i]))
            return fail(why, "--bbox: '" + parts[static_cast<size_t>(i)] + "' is not a number");
    if (v[0] < -180.0 || v[2] > 180.0 || v[1] < -90.0 || v[3] > 90.0)
        return fail(why, "--bbox: longitudes in -180..180 and latitudes in -90..90, please");
    if (!(v[0] < v[2]) || !(v[1] < v[3]))
        return fail(why, "--bbox: min must be below max (minlon,minlat,maxlon,maxlat), not '" + text + "'");
    const double halo = out.halo_m;
    out = Region{};
    out.halo_m = halo;
    out.min_lon_deg = v[0];
    out.min_lat_deg = v[1];
    out.max_lon_deg = v[2];
    out.max_lat_deg = v[3];
    return true;
}

bool Region::owns(double lon_deg, double lat_deg) const {
    if (zoom >= 0) {
        long tx = 0, ty = 0;
        tile_of(lon_deg, lat_deg, zoom, tx, ty);
        return tx == x && ty == y;
    }
    return lon_deg >= min_lon_deg && lon_deg < max_lon_deg && lat_deg >= min_lat_deg && lat_deg < max_lat_deg;
}

std::string Region::name() const {
    if (zoom >= 0) return std::to_string(zoom) + "/" + std::to_string(x) + "/" + std::to_string(y);
    std::ostringstream s;
    s.precision(17);
    s << "bbox:" << min_lon_deg << "," << min_lat_deg << "," << max_lon_deg << "," << max_lat_deg;
    return s.str();
}

bool region_owns_arc(const Region &region, const Arc &arc, const MetricFrame &frame) {
    XY mid, tangent;
    point_at(arc.points, 0.5 * polyline_length_m(arc.points), mid, tangent);
    double lon = 0.0, lat = 0.0;
    frame.to_lonlat(mid, lon, lat);
    return region.owns(lon, lat);
}

}  // namespace extract
}  // namespace ut
