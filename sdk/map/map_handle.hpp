// The opaque ut_map of ut.h: the in-memory map, whichever source made it.
#pragma once

#include <string>

#include "map/map_data.hpp"

struct ut_map {
    ut::map::MapData data;
    std::string path;  // the file of a map opened by region, for ut_map_recentre(); else empty
};
