// Buildings from a CityGML file (LoD1 and LoD2, CityGML 1.0 and 2.0) through libcitygml:
// one footprint and one facade height per building or building part (model3d.hpp).
#pragma once

#include <cstddef>
#include <string>

#include "model3d.hpp"

namespace ut {
namespace extract {

// Members per batch of read_citygml() by default, and the most bytes of members in one.
inline constexpr size_t kCityGmlBatchObjects = 64;
inline constexpr size_t kCityGmlBatchBytes = size_t{64} << 20;

// Reads every bldg:Building and bldg:BuildingPart of the file, by the rule of
// add_model3d_building(). srs_name: the model's, else the objects' envelopes'; two
// different ones are an Error. Throws ut::extract::Error when the file cannot be parsed.
// The file is streamed: libxml2's reader cuts it into batches of batch_objects top-level
// members (cityObjectMember), each parsed by libcitygml as a document of its own, so memory
// follows the batch, not the file; the buildings and warnings do not depend on the batch
// size. batch_objects 0: the whole file at once by libcitygml (as before streaming).
Model3dRead read_citygml(const std::string &path, size_t batch_objects = kCityGmlBatchObjects);

}  // namespace extract
}  // namespace ut
