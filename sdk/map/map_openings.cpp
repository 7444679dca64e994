// The openings of a map's arcs (layout 1.2, "Streets that meet" in ut.h): lookup and the C API.
#include <algorithm>
#include <cmath>
#include <cstddef>

#include "map/map_data.hpp"
#include "map/map_handle.hpp"
#include "urbantrench/ut.h"

namespace ut::map {

void arc_openings(const MapData &data, uint32_t arc, size_t *first, size_t *count) {
    const auto by_arc = [](const Opening &o, uint32_t a) { return o.arc < a; };
    const auto lo = std::lower_bound(data.openings.begin(), data.openings.end(), arc, by_arc);
    auto hi = lo;
    while (hi != data.openings.end() && hi->arc == arc) ++hi;
    *first = static_cast<size_t>(lo - data.openings.begin());
    *count = static_cast<size_t>(hi - lo);
}

size_t match_openings(const ut_map *map, const ut_match &m, ut_opening out[UT_MAX_OPENINGS_PER_ARC]) {
    if (map == nullptr) return 0;
    const auto &arcs = map->data.arcs;
    const auto it = std::lower_bound(arcs.begin(), arcs.end(), m.arc_id,
                                     [](const Arc &a, int64_t id) { return a.arc_id < id; });
    // The same arc as the map's: its id and its length (a match made on this map carries both).
    if (it == arcs.end() || it->arc_id != m.arc_id || !(std::fabs(it->length_m - m.arc_length_m) <= 1e-6))
        return 0;
    size_t first = 0, n = 0;
    arc_openings(map->data, static_cast<uint32_t>(it - arcs.begin()), &first, &n);
    n = n < UT_MAX_OPENINGS_PER_ARC ? n : UT_MAX_OPENINGS_PER_ARC;
    for (size_t k = 0; k < n; ++k) {
        const Opening &o = map->data.openings[first + k];
        out[k] = ut_opening{};
        out[k].start_m = o.start_m;
        out[k].end_m = o.end_m;
        out[k].side = o.side;
    }
    return n;
}

}  // namespace ut::map

extern "C" ut_status ut_map_openings(const ut_map *map, int64_t arc_id, ut_opening *openings, size_t capacity,
                                     size_t *count) {
    if (map == nullptr || count == nullptr || (openings == nullptr && capacity > 0)) return UT_ERR_NULL_ARGUMENT;
    const auto &arcs = map->data.arcs;
    const auto it = std::lower_bound(arcs.begin(), arcs.end(), arc_id,
                                     [](const ut::map::Arc &a, int64_t id) { return a.arc_id < id; });
    if (it == arcs.end() || it->arc_id != arc_id) return UT_ERR_MAP_NO_ARC_NEAR;
    size_t first = 0, n = 0;
    ut::map::arc_openings(map->data, static_cast<uint32_t>(it - arcs.begin()), &first, &n);
    for (size_t k = 0; k < n && k < capacity; ++k) {
        const ut::map::Opening &o = map->data.openings[first + k];
        ut_opening out{};
        out.start_m = o.start_m;
        out.end_m = o.end_m;
        out.side = o.side;
        openings[k] = out;
    }
    *count = n;
    return UT_OK;
}
