// The C API of the trench map: exceptions stop here.
#include <cmath>
#include <memory>
#include <new>

#include "map/map_data.hpp"
#include "urbantrench/ut.h"

struct ut_map {
    ut::map::MapData data;
};

extern "C" {

ut_status ut_map_open(const char *path, ut_map **map) {
    if (map == nullptr) return UT_ERR_NULL_ARGUMENT;
    *map = nullptr;
    if (path == nullptr) return UT_ERR_NULL_ARGUMENT;
    try {
        auto handle = std::make_unique<ut_map>();
        const ut_status s = ut::map::read_map_file(path, &handle->data);
        if (s != UT_OK) return s;
        ut::map::build_index(&handle->data);
        *map = handle.release();
        return UT_OK;
    } catch (const std::bad_alloc &) {
        return UT_ERR_OUT_OF_MEMORY;
    } catch (...) {
        return UT_ERR_INTERNAL;
    }
}

void ut_map_close(ut_map *map) {
    delete map;
}

ut_status ut_map_info_get(const ut_map *map, ut_map_info *info) {
    if (map == nullptr || info == nullptr) return UT_ERR_NULL_ARGUMENT;
    *info = map->data.info;
    return UT_OK;
}

ut_status ut_map_match(const ut_map *map, double lat_deg, double lon_deg, double heading_deg,
                       double max_distance_m, ut_match *match) {
    if (map == nullptr || match == nullptr) return UT_ERR_NULL_ARGUMENT;
    // The best candidate goes to a local first: *match is written only on success.
    ut_match best;
    size_t count = 0;
    const ut_status s =
        ut::map::query_candidates(map->data, lat_deg, lon_deg, heading_deg, max_distance_m, &best, 1, &count);
    if (s != UT_OK) return s;
    if (count != 1) return UT_ERR_INTERNAL;
    *match = best;
    return UT_OK;
}

ut_status ut_map_candidates(const ut_map *map, double lat_deg, double lon_deg, double heading_deg,
                            double max_distance_m, ut_match *matches, size_t capacity, size_t *count) {
    if (map == nullptr) return UT_ERR_NULL_ARGUMENT;
    return ut::map::query_candidates(map->data, lat_deg, lon_deg, heading_deg, max_distance_m, matches,
                                     capacity, count);
}

}  // extern "C"
