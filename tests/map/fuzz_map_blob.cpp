// libFuzzer target: the SDK's GeoPackage geometry blob parser. A blob it accepts must hold
// what the map reader relies on: at least two points, every one a longitude/latitude in range.
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "map/gpkg_geometry.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    ut::map::GpkgLineString line;
    const ut::map::GeometryError e = ut::map::parse_gpkg_linestring(data, size, &line, 10000);
    if (ut::map::geometry_error_str(e) == nullptr) std::abort();
    if (e != ut::map::GeometryError::kNone) return 0;
    if (line.points.size() < 2 || line.points.size() > 10000) std::abort();
    for (const ut::map::LonLat &p : line.points)
        if (!(p.lon_deg >= -180.0 && p.lon_deg <= 180.0 && p.lat_deg >= -90.0 && p.lat_deg <= 90.0)) std::abort();
    return 0;
}
