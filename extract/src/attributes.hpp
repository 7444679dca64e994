// Attribute values of roads and buildings as the sources spell them: heights and
// levels (declared in layers.hpp), tunnel flags, road-class lists. No GDAL here, so
// that the fuzz target can build these parsers on their own.
#pragma once

#include <string>
#include <vector>

namespace ut {
namespace extract {

// The bottom of a facade (min_height): spelled like a height, but 0 is valid; false for
// garbage or values outside [0, 1000] m.
bool parse_min_height_m(const std::string &text, double &min_height_m);

// A tunnel/brunnel value that means the road is underground: anything but empty, "no",
// "building_passage" (a street under a building is still a street) and the other
// brunnel values "bridge" and "ford".
bool is_tunnel_value(const std::string &value);

// A comma-separated list of road classes ("primary, secondary,,service"): items trimmed,
// empty items dropped, order kept.
std::vector<std::string> parse_road_classes(const std::string &text);

}  // namespace extract
}  // namespace ut
