// Stable arc ids, derived from what an arc is, not from where it came in the input.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "urbantrench/extract/extract.hpp"

namespace ut {
namespace extract {

// Ids stay below 2^53 so that a double (a CSV reader, a spreadsheet) holds them exactly.
constexpr std::int64_t kMaxArcId = (std::int64_t{1} << 53) - 1;

// The arc's identity: its source id and its vertices on a 1 cm grid of the metric CRS.
std::string arc_key(const Arc &arc);

// 53 bits of SHA-256 of the key, in [1, kMaxArcId].
std::int64_t arc_id_of_key(const std::string &key);

// Gives every arc its id from its key. Arcs with the same id (the same key repeated, or a
// hash collision) take the next free id in the order of their full content, so the set
// of arcs alone decides every id, whatever their order in the vector.
void assign_stable_arc_ids(const std::vector<Arc *> &arcs);

}  // namespace extract
}  // namespace ut
