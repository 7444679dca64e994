// Buildings from a CityGML file (LoD1 and LoD2, CityGML 1.0 and 2.0) through libcitygml:
// one footprint and one facade height per building or building part.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace ut {
namespace extract {

// A ring of a footprint in the file's CRS (x, y; z dropped), open.
struct CityGmlRing {
    std::vector<double> x, y;
};

struct CityGmlBuilding {
    std::string gml_id;
    bool is_part = false;             // a bldg:BuildingPart (its own volume and walls)
    std::vector<CityGmlRing> rings;   // polygons whose union is the footprint (exterior rings)
    double ground_z = 0.0;            // terrain at the wall foot, file's height datum
    double eave_z = 0.0;              // where the roof starts (flat roof: its top)
    double ridge_z = 0.0;             // highest roof point
    double measured_height_m = -1.0;  // bldg:measuredHeight, -1 when not given
    bool from_surfaces = false;       // ground/roof surfaces given (LoD2); else the solid's extent
};

struct CityGmlRead {
    std::string srs_name;  // of the model, else of the first geometry that has one; may be empty
    std::vector<CityGmlBuilding> buildings;
    std::map<std::string, long> warnings;  // skipped/odd objects by reason
};

// Reads every bldg:Building and bldg:BuildingPart of the file. The footprint comes from the
// ground surfaces, else from the 2D shadow of the roof surfaces, else (LoD1) from the
// solid's polygons; the facade height is eave_z - ground_z, where eave_z is the median of
// the lowest points of the roof surfaces weighted by their plan area (the height of the
// wall that blocks or reflects, not of the ridge behind it). Throws ut::extract::Error when
// the file cannot be parsed.
CityGmlRead read_citygml(const std::string &path);

}  // namespace extract
}  // namespace ut
