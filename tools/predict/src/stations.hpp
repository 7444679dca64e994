// Stations along the arcs of a trench map: the extractor's casting stations (the arc's
// `stations` count, evenly spaced at (k + 1/2) L / n) or a given spacing, each with the
// street the SDK matches there (ut_map_candidates, the entry of the station's own arc).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "predict.hpp"

namespace ut::predict {

struct LonLat {
    double lon_deg = 0.0, lat_deg = 0.0;
};

struct Arc {
    std::int64_t arc_id = 0;
    int stations = 1;  // the map's casting stations
    std::vector<LonLat> points;
};

struct BBox {
    double min_lon_deg = -180, min_lat_deg = -90, max_lon_deg = 180, max_lat_deg = 90;
    bool contains(const LonLat &p) const {
        return p.lon_deg >= min_lon_deg && p.lon_deg <= max_lon_deg && p.lat_deg >= min_lat_deg &&
               p.lat_deg <= max_lat_deg;
    }
};

struct Station {
    std::int64_t arc_id = 0;
    int index = 0;  // along the arc, from its first vertex
    double along_m = 0.0;
    LonLat point;              // on the arc axis
    std::vector<LonLat> piece;  // the stretch of the arc the station stands for, for the output layers
    StationStreet street;       // lateral offset 0: the axis
};

// The arcs of the map's ut_arcs table (via GDAL), those with a vertex inside bbox.
// Throws std::runtime_error with a message when the file or table cannot be read.
std::vector<Arc> read_arcs(const std::string &map_path, const BBox &bbox);

// Length of a lon/lat polyline, chord by chord in a local tangent plane (metres).
double polyline_length_m(const std::vector<LonLat> &points);
// The point at along_m (clamped to the ends) and the stretch [from_m, to_m] of the polyline.
LonLat point_along(const std::vector<LonLat> &points, double along_m);
std::vector<LonLat> sub_polyline(const std::vector<LonLat> &points, double from_m, double to_m);

// Stations of each arc (spacing_m <= 0: the map's own station count), with their street
// from the SDK. Stations where the SDK does not return the arc are counted in *warnings.
std::vector<Station> make_stations(const ut_map *map, const std::vector<Arc> &arcs, double spacing_m,
                                   std::map<std::string, long> *warnings);

}  // namespace ut::predict
