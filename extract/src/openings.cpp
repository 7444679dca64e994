// Openings: where one side of an arc opens onto a cross street at an end node (ut_openings).
//
// From the road graph, not from the stations: a station's perpendicular cast that finds no
// facade near a node cannot tell a cross street from a gap between two buildings or a
// courtyard, the stations are 5 m apart, and the opening reaches past the arc's end where the
// arc has no stations at all. The graph says where a street meets, and the cross arc's own
// casts say how wide its corridor is.
#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include "urbantrench/extract/extract.hpp"

namespace ut {
namespace extract {

namespace {

// As split_roads matches vertices: on a 1 cm grid of the metric CRS.
using NodeKey = std::pair<long long, long long>;
NodeKey key_of(const XY &p) {
    return {std::llround(p.x_m / 0.01), std::llround(p.y_m / 0.01)};
}

struct End {
    const ArcProfile *profile;
    bool last;  // the arc's last vertex is the node
};

XY unit(double x, double y) {
    const double n = std::hypot(x, y);
    return n > 0.0 ? XY{x / n, y / n} : XY{0.0, 0.0};
}

double cross(const XY &a, const XY &b) {
    return a.x_m * b.y_m - a.y_m * b.x_m;
}

// The arc's digitised direction at one end, and the direction leaving the node along it.
XY end_tangent(const Arc &arc, bool last) {
    const std::vector<XY> &p = arc.points;
    const size_t n = p.size();
    return last ? unit(p[n - 1].x_m - p[n - 2].x_m, p[n - 1].y_m - p[n - 2].y_m)
                : unit(p[1].x_m - p[0].x_m, p[1].y_m - p[0].y_m);
}

// Along-track offset from the node (along tangent t) where the line base + t * v meets the line
// q + d * u.
double meet(const XY &base, const XY &t, const XY &q, const XY &d) {
    const XY w{q.x_m - base.x_m, q.y_m - base.y_m};
    return cross(w, d) / cross(t, d);
}

}  // namespace

void find_openings(std::vector<ArcProfile> &profiles, const std::vector<ArcProfile> &cross_streets,
                   const OpeningOptions &opt) {
    for (ArcProfile &ap : profiles) ap.openings.clear();
    if (!opt.enabled) return;
    std::map<NodeKey, std::vector<End>> ends;
    const std::vector<ArcProfile> *lists[] = {&profiles, &cross_streets};
    for (const std::vector<ArcProfile> *list : lists)
        for (const ArcProfile &ap : *list) {
            if (ap.arc.points.size() < 2) continue;
            ends[key_of(ap.arc.points.front())].push_back({&ap, false});
            ends[key_of(ap.arc.points.back())].push_back({&ap, true});
        }
    const double min_sin = std::sin(opt.min_angle_deg * M_PI / 180.0);
    for (ArcProfile &ap : profiles) {
        const Arc &a = ap.arc;
        if (a.points.size() < 2) continue;
        for (bool last : {false, true}) {
            const XY node = last ? a.points.back() : a.points.front();
            const double s_node = last ? a.length_m : 0.0;
            const XY t = end_tangent(a, last);
            const XY left{-t.y_m, t.x_m};
            for (const End &e : ends[key_of(node)]) {
                if (e.profile == &ap && e.last == last) continue;  // this very end
                const Arc &b = e.profile->arc;
                const XY tb = end_tangent(b, e.last);
                // B leaves the node backwards along its digitised direction at its last vertex.
                const XY leaving = e.last ? XY{-tb.x_m, -tb.y_m} : tb;
                const double s = cross(t, leaving);  // sin of the angle, > 0: to the left
                if (std::fabs(s) < min_sin) continue;
                const int side = s > 0.0 ? +1 : -1;
                const SideProfile &own = side > 0 ? ap.left : ap.right;
                if (own.hits == 0) continue;  // no facade on that side: nothing to open
                const XY base{node.x_m + side * own.width_m * left.x_m, node.y_m + side * own.width_m * left.y_m};
                const XY left_b{-tb.y_m, tb.x_m};
                const SideProfile &bl = e.profile->left, &br = e.profile->right;
                const double wl = std::min(bl.width_m, opt.max_cross_half_width_m);
                const double wr = std::min(br.width_m, opt.max_cross_half_width_m);
                const XY q_left{node.x_m + wl * left_b.x_m, node.y_m + wl * left_b.y_m};
                const XY q_right{node.x_m - wr * left_b.x_m, node.y_m - wr * left_b.y_m};
                const double v1 = meet(base, t, q_left, tb), v2 = meet(base, t, q_right, tb);
                Opening o;
                o.side = side;
                o.start_m = s_node + std::min(v1, v2);
                o.end_m = s_node + std::max(v1, v2);
                // Inside the arc: no farther from the node than the first station that found
                // this side's facade where the side's width says it is.
                const std::vector<double> &w = side > 0 ? ap.station_w_left_m : ap.station_w_right_m;
                const size_t n = std::min(w.size(), ap.station_s_m.size());
                for (size_t k = 0; k < n; ++k) {
                    const size_t i = last ? n - 1 - k : k;
                    if (!(w[i] <= own.width_m + opt.station_tolerance_m)) continue;  // no facade there
                    if (last)
                        o.start_m = std::max(o.start_m, ap.station_s_m[i]);
                    else
                        o.end_m = std::min(o.end_m, ap.station_s_m[i]);
                    break;
                }
                o.at_last_node = last;
                o.cross_arc_id = b.arc_id;
                // The SDK's bounds (sdk/map: 500 m past either end, 500 m wide): never met by a
                // street's corridor at 30 degrees or more, checked all the same.
                if (std::isfinite(o.start_m) && std::isfinite(o.end_m) && o.end_m > o.start_m &&
                    o.end_m - o.start_m <= 500.0 && o.start_m >= -500.0 && o.end_m <= a.length_m + 500.0)
                    ap.openings.push_back(o);
            }
        }
        // The widest are kept if a node has more streets than the SDK takes.
        if (ap.openings.size() > opt.max_per_arc) {
            std::stable_sort(ap.openings.begin(), ap.openings.end(), [](const Opening &x, const Opening &y) {
                return x.end_m - x.start_m > y.end_m - y.start_m;
            });
            ap.openings.resize(opt.max_per_arc);
        }
        std::sort(ap.openings.begin(), ap.openings.end(), [](const Opening &x, const Opening &y) {
            if (x.side != y.side) return x.side > y.side;  // left first, as the SDK sorts them
            if (x.start_m != y.start_m) return x.start_m < y.start_m;
            if (x.end_m != y.end_m) return x.end_m < y.end_m;
            return x.cross_arc_id < y.cross_arc_id;
        });
    }
}

}  // namespace extract
}  // namespace ut
