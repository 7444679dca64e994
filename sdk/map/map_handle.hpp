// The opaque ut_map of ut.h: the in-memory map, whichever source made it.
#pragma once

#include <string>

#include "map/map_data.hpp"

struct ut_map {
    ut::map::MapData data;
    std::string path;  // the file of a map opened by region, for ut_map_recentre(); else empty
    // A map of ut_map_from_arcs_in / ut_map_from_arcs: every array is cut from one block that
    // starts with this handle (arena covers the rest). block_bytes: that block's size.
    ut::map::Arena arena;
    size_t block_bytes = 0;
    bool caller_memory = false;  // ut_map_from_arcs_in: ut_map_close frees nothing
    void *heap_block = nullptr;  // ut_map_from_arcs: the block ut_map_close frees

    ut_map() = default;
    explicit ut_map(ut::map::Arena a) : data(&arena), arena(a) {}
};
