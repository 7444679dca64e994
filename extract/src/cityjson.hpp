// Buildings from a CityJSON file (1.0, 1.1, 2.0) through nlohmann-json: one footprint and
// one facade height per Building and BuildingPart (model3d.hpp), from the geometry of the
// highest level of detail up to 2.x that the object has.
#pragma once

#include <string>

#include "model3d.hpp"

namespace ut {
namespace extract {

// srs_name: metadata.referenceSystem made an OGC name ("EPSG:7415"), empty when the file
// gives none. Objects with a malformed geometry are counted and skipped; a file that is not
// CityJSON (or not JSON) is an Error. A CityJSONSeq file (CityJSON Text Sequences, `.jsonl`:
// a CityJSON header line, then one CityJSONFeature per line with its own vertices) is read a
// line at a time, so memory grows with the buildings kept, not with the file; a line that is
// not a feature (damaged, cut short) is counted and skipped. The same objects give the same
// buildings from either form (a document's in the order of their ids, a sequence's in the
// order of its lines).
Model3dRead read_cityjson(const std::string &path);

}  // namespace extract
}  // namespace ut
