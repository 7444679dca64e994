// Buildings from a CityGML file (LoD1 and LoD2, CityGML 1.0 and 2.0) through libcitygml:
// one footprint and one facade height per building or building part (model3d.hpp).
#pragma once

#include <string>

#include "model3d.hpp"

namespace ut {
namespace extract {

// Reads every bldg:Building and bldg:BuildingPart of the file, by the rule of
// add_model3d_building(). srs_name: the model's, else the objects' envelopes'; two
// different ones are an Error. Throws ut::extract::Error when the file cannot be parsed.
Model3dRead read_citygml(const std::string &path);

}  // namespace extract
}  // namespace ut
