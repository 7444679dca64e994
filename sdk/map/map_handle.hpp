// The opaque ut_map of ut.h: the in-memory map, whichever source made it.
#pragma once

#include "map/map_data.hpp"

struct ut_map {
    ut::map::MapData data;
};
