// Splitting road lines into arcs between nodes.
#include <cmath>
#include <map>
#include <utility>

#include "urbantrench/extract/extract.hpp"
#include "geometry.hpp"

namespace ut {
namespace extract {

namespace {

// Vertices are matched by position on a 1 cm grid: shared OSM nodes project to the
// same coordinates, and MVT lines share their integer tile grid.
using NodeKey = std::pair<long long, long long>;
constexpr double kNodeGridM = 0.01;

NodeKey key_of(const XY &p) {
    return {std::llround(p.x_m / kNodeGridM), std::llround(p.y_m / kNodeGridM)};
}

}  // namespace

std::vector<Arc> split_roads(const std::vector<Road> &roads) {
    std::map<NodeKey, int> uses;
    for (const Road &r : roads)
        for (const XY &p : r.points) ++uses[key_of(p)];

    std::vector<Arc> arcs;
    for (const Road &r : roads) {
        Arc cur;
        cur.source_id = r.source_id;
        cur.name = r.name;
        cur.road_class = r.road_class;
        cur.points.push_back(r.points.front());
        for (size_t i = 1; i < r.points.size(); ++i) {
            cur.points.push_back(r.points[i]);
            const bool last = i + 1 == r.points.size();
            if (last || uses[key_of(r.points[i])] >= 2) {
                cur.length_m = polyline_length_m(cur.points);
                if (cur.length_m > 0.0) arcs.push_back(cur);
                cur.points.clear();
                cur.points.push_back(r.points[i]);
            }
        }
    }
    for (size_t i = 0; i < arcs.size(); ++i) arcs[i].arc_id = static_cast<std::int64_t>(i + 1);
    return arcs;
}

}  // namespace extract
}  // namespace ut
