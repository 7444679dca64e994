// ut_map_open: a map from a GeoPackage file (SQLite, map_reader.cpp). Exceptions stop here.
#include <memory>
#include <new>

#include "map/map_data.hpp"
#include "map/map_handle.hpp"
#include "urbantrench/ut.h"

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

}  // extern "C"
