// Synthetic inputs for when no real data is at hand: a procedurally generated city
// (street grid, perimeter blocks of varied heights with gaps, open squares and a few
// towers) as GeoJSON the extractor reads, and a nominal GPS + Galileo constellation as
// a RINEX 3 navigation file with synthetic broadcast ephemerides.
#pragma once

#include <cstdint>
#include <string>

#include "ut/gnss/types.hpp"

namespace ut::sim {

struct CityOptions {
    double origin_lat_deg = 47.3769, origin_lon_deg = 8.5417;
    int blocks_x = 6, blocks_y = 6;
    std::uint64_t seed = 1;
};

// Writes dir/buildings.geojson (Polygon features; "height" in metres, some with
// "building:levels" only, some with no height at all) and dir/roads.geojson
// (LineString features with "highway" and "name", split-ready: every crossing is a
// shared vertex). Returns a one-line description. Throws std::runtime_error.
std::string generate_city(const std::string &dir, const CityOptions &opt);

// Writes a RINEX 3.03 mixed navigation file: GPS Walker 24/6/2 (55 deg, 26 560 km) and
// Galileo Walker 24/3/1 (56 deg, 29 600 km), one record per satellite every 2 h from
// the start of the day of `day` to 24 h later, with Klobuchar coefficients in the header.
void generate_nav(const std::string &path, const ut::gnss::GpsTime &day, std::uint64_t seed);

}  // namespace ut::sim
