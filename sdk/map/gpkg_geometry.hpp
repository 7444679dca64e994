// GeoPackage binary geometry (OGC 12-128r18 §2.1.3) holding an ISO/EWKB LineString.
// Parsed here rather than through a GIS library because the SDK links only SQLite.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace ut::map {

struct LonLat {
    double lon_deg;
    double lat_deg;
};

enum class GeometryError {
    kNone = 0,
    kTooShort,       // ends before its header, envelope or points
    kBadMagic,       // does not start with "GP"
    kBadVersion,     // GeoPackage binary version other than 1 (byte 0)
    kBadFlags,       // reserved bits, an invalid envelope code or the extended-type bit
    kEmpty,          // the empty-geometry flag is set
    kNotLineString,  // a WKB type other than LineString (2D, Z, M or ZM)
    kTooFewPoints,   // fewer than two points
    kTrailingBytes,  // bytes left after the last point
    kBadCoordinate,  // a NaN or a longitude/latitude outside [-180, 180] / [-90, 90]
    kTooManyPoints,  // more points than the caller's limit
};

struct GpkgLineString {
    int32_t srs_id = 0;
    std::vector<LonLat> points;  // x = longitude, y = latitude (GeoPackage axis order)
};

// Parses blob into *out (its points vector is reused; allocation happens only at map open).
// A point count above max_points is refused before anything is reserved.
GeometryError parse_gpkg_linestring(const uint8_t *blob, size_t size, GpkgLineString *out,
                                    uint32_t max_points = UINT32_MAX);

const char *geometry_error_str(GeometryError error);

}  // namespace ut::map
