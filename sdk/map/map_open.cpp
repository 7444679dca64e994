// ut_map_open, ut_map_open_region, ut_map_recentre: maps from a GeoPackage file (SQLite,
// map_reader.cpp). Exceptions stop here.
#include <algorithm>
#include <cmath>
#include <memory>
#include <new>
#include <utility>

#include "map/map_data.hpp"
#include "map/map_handle.hpp"
#include "urbantrench/ut.h"

namespace {

ut_status check_box(double min_lat_deg, double min_lon_deg, double max_lat_deg, double max_lon_deg) {
    for (double v : {min_lat_deg, min_lon_deg, max_lat_deg, max_lon_deg})
        if (!std::isfinite(v)) return UT_ERR_NOT_FINITE;
    for (double lat : {min_lat_deg, max_lat_deg})
        if (lat < -90.0 || lat > 90.0) return UT_ERR_LATITUDE_OUT_OF_RANGE;
    for (double lon : {min_lon_deg, max_lon_deg})
        if (lon < -180.0 || lon > 180.0) return UT_ERR_REGION_INVALID;
    if (!(min_lat_deg < max_lat_deg && min_lon_deg < max_lon_deg)) return UT_ERR_REGION_INVALID;
    return UT_OK;
}

// Reads a file whole (region NULL) or by region into a new handle.
ut_status open_file(const char *path, const ut::map::Region *region, std::unique_ptr<ut_map> *out) {
    auto handle = std::make_unique<ut_map>();
    const ut_status s = ut::map::read_map_file(path, &handle->data, region);
    if (s != UT_OK) return s;
    const ut_status built = ut::map::build_index(&handle->data);
    if (built != UT_OK) return built;
    if (region != nullptr) handle->path = path;
    *out = std::move(handle);
    return UT_OK;
}

// open_file() behind the C API: the handle into *map on UT_OK, every exception a status.
ut_status open_guarded(const char *path, const ut::map::Region *region, ut_map **map) {
    try {
        std::unique_ptr<ut_map> handle;
        const ut_status s = open_file(path, region, &handle);
        if (s == UT_OK) *map = handle.release();
        return s;
    } catch (const std::bad_alloc &) {
        return UT_ERR_OUT_OF_MEMORY;
    } catch (...) {
        return UT_ERR_INTERNAL;
    }
}

}  // namespace

extern "C" {

ut_status ut_map_open(const char *path, ut_map **map) {
    if (map == nullptr) return UT_ERR_NULL_ARGUMENT;
    *map = nullptr;
    if (path == nullptr) return UT_ERR_NULL_ARGUMENT;
    return open_guarded(path, nullptr, map);
}

ut_status ut_map_open_region(const char *path, double min_lat_deg, double min_lon_deg, double max_lat_deg,
                             double max_lon_deg, ut_map **map) {
    if (map == nullptr) return UT_ERR_NULL_ARGUMENT;
    *map = nullptr;
    if (path == nullptr) return UT_ERR_NULL_ARGUMENT;
    const ut_status box = check_box(min_lat_deg, min_lon_deg, max_lat_deg, max_lon_deg);
    if (box != UT_OK) return box;
    ut::map::Region region;
    region.whole = false;
    region.min_lat_deg = min_lat_deg;
    region.min_lon_deg = min_lon_deg;
    region.max_lat_deg = max_lat_deg;
    region.max_lon_deg = max_lon_deg;
    return open_guarded(path, &region, map);
}

ut_status ut_map_recentre(ut_map *map, double lat_deg, double lon_deg) {
    if (map == nullptr) return UT_ERR_NULL_ARGUMENT;
    if (!std::isfinite(lat_deg) || !std::isfinite(lon_deg)) return UT_ERR_NOT_FINITE;
    if (lat_deg < -90.0 || lat_deg > 90.0) return UT_ERR_LATITUDE_OUT_OF_RANGE;
    const ut::map::Region &old = map->data.region;
    if (old.whole) return UT_OK;  // every arc is loaded already
    try {
        // The same spans, centred on the point, shifted back inside [-90, 90] x [-180, 180]
        // where they would leave it (no box crosses the antimeridian).
        const double half_lat = 0.5 * (old.max_lat_deg - old.min_lat_deg);
        const double half_lon = 0.5 * (old.max_lon_deg - old.min_lon_deg);
        const double lon = std::remainder(lon_deg, 360.0);
        const double lat_c = std::clamp(lat_deg, -90.0 + half_lat, 90.0 - half_lat);
        const double lon_c = std::clamp(lon, -180.0 + half_lon, 180.0 - half_lon);
        ut::map::Region region;
        region.whole = false;
        region.min_lat_deg = std::max(lat_c - half_lat, -90.0);
        region.max_lat_deg = std::min(lat_c + half_lat, 90.0);
        region.min_lon_deg = std::max(lon_c - half_lon, -180.0);
        region.max_lon_deg = std::min(lon_c + half_lon, 180.0);
        std::unique_ptr<ut_map> fresh;
        const ut_status s = open_file(map->path.c_str(), &region, &fresh);
        if (s != UT_OK) return s;  // the map stays as it was
        map->data = std::move(fresh->data);
        return UT_OK;
    } catch (const std::bad_alloc &) {
        return UT_ERR_OUT_OF_MEMORY;
    } catch (...) {
        return UT_ERR_INTERNAL;
    }
}

}  // extern "C"
