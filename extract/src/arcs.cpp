// Splitting road lines into arcs between nodes.
#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <tuple>
#include <utility>

#include "urbantrench/extract/extract.hpp"
#include "arc_ids.hpp"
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

bool points_less(const std::vector<XY> &a, const std::vector<XY> &b) {
    return std::lexicographical_compare(a.begin(), a.end(), b.begin(), b.end(), [](const XY &p, const XY &q) {
        return std::tie(p.x_m, p.y_m) < std::tie(q.x_m, q.y_m);
    });
}

}  // namespace

std::string arc_key(const Arc &arc) {
    std::string key = std::to_string(arc.source_id);
    for (const XY &p : arc.points) {
        const NodeKey k = key_of(p);
        key += ';' + std::to_string(k.first) + ',' + std::to_string(k.second);
    }
    return key;
}

std::int64_t arc_id_of_key(const std::string &key) {
    const std::string hex = sha256_hex(key);
    const std::uint64_t bits = std::stoull(hex.substr(0, 14), nullptr, 16) >> 3;  // 56 -> 53 bits
    const auto id = static_cast<std::int64_t>(bits);
    return id == 0 ? 1 : id;
}

void assign_stable_arc_ids(const std::vector<Arc *> &arcs) {
    struct Entry {
        std::int64_t id;
        std::string key;
        Arc *arc;
    };
    std::vector<Entry> entries;
    entries.reserve(arcs.size());
    for (Arc *a : arcs) {
        std::string key = arc_key(*a);
        const std::int64_t id = arc_id_of_key(key);
        entries.push_back(Entry{id, std::move(key), a});
    }
    std::sort(entries.begin(), entries.end(), [](const Entry &a, const Entry &b) {
        if (a.id != b.id) return a.id < b.id;
        if (a.key != b.key) return a.key < b.key;
        if (a.arc->name != b.arc->name) return a.arc->name < b.arc->name;
        if (a.arc->road_class != b.arc->road_class) return a.arc->road_class < b.arc->road_class;
        return points_less(a.arc->points, b.arc->points);
    });
    std::set<std::int64_t> used;
    for (const Entry &e : entries) {
        std::int64_t id = e.id;
        while (used.count(id)) id = id == kMaxArcId ? 1 : id + 1;
        used.insert(id);
        e.arc->arc_id = id;
    }
}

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
    std::vector<Arc *> ptrs;
    ptrs.reserve(arcs.size());
    for (Arc &a : arcs) ptrs.push_back(&a);
    assign_stable_arc_ids(ptrs);
    return arcs;
}

}  // namespace extract
}  // namespace ut
