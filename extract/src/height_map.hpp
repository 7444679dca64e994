// The building height raster the extraction used (utrench-extract --height-map): for
// checking the map in a GIS next to it, and for tools that ray-march heights.
#pragma once

#include <string>
#include <vector>

#include "urbantrench/extract/layers.hpp"

namespace ut::io {
class AtomicFile;
}

namespace ut {
namespace extract {

// Writes a two-band GeoTIFF in the map's metric CRS over the buildings' extent: band 1
// (Float32, metres, nodata 0) the facade height of the building covering each cell centre
// (the taller where footprints overlap); band 2 (Float32) 1 on every cell a footprint's
// outline touches (the facades), else 0 (GeoTIFF keeps one nodata value, 0, for both). Cells of
// cell_m metres; more than max_cells cells is an Error. Written to a temporary file, then
// renamed: a failure leaves an existing file as it was. With `staged`, the complete file is
// left in it, written and fsynced, for the caller to commit() (with the other outputs).
void write_height_map(const std::string &path, const std::vector<Building> &buildings,
                      const MetricFrame &frame, double cell_m, double max_cells = 4e8,
                      ut::io::AtomicFile *staged = nullptr);

}  // namespace extract
}  // namespace ut
