// Small planar helpers on metric polylines.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "urbantrench/extract/layers.hpp"

namespace ut {
namespace extract {

inline double polyline_length_m(const std::vector<XY> &pts) {
    double len = 0.0;
    for (size_t i = 1; i < pts.size(); ++i)
        len += std::hypot(pts[i].x_m - pts[i - 1].x_m, pts[i].y_m - pts[i - 1].y_m);
    return len;
}

// Point and unit tangent at arc length s (clamped to the line).
inline void point_at(const std::vector<XY> &pts, double s, XY &p, XY &tangent) {
    double acc = 0.0;
    for (size_t i = 1; i < pts.size(); ++i) {
        const double dx = pts[i].x_m - pts[i - 1].x_m, dy = pts[i].y_m - pts[i - 1].y_m;
        const double seg = std::hypot(dx, dy);
        if (seg <= 0.0) continue;
        if (acc + seg >= s || i + 1 == pts.size()) {
            const double u = std::min(1.0, std::max(0.0, (s - acc) / seg));
            p = XY{pts[i - 1].x_m + u * dx, pts[i - 1].y_m + u * dy};
            tangent = XY{dx / seg, dy / seg};
            return;
        }
        acc += seg;
    }
    p = pts.front();
    tangent = XY{1.0, 0.0};
}

// The part of the polyline between arc lengths s0 < s1.
inline std::vector<XY> sub_polyline(const std::vector<XY> &pts, double s0, double s1) {
    std::vector<XY> out;
    XY p, t;
    point_at(pts, s0, p, t);
    out.push_back(p);
    double acc = 0.0;
    for (size_t i = 1; i < pts.size(); ++i) {
        acc += std::hypot(pts[i].x_m - pts[i - 1].x_m, pts[i].y_m - pts[i - 1].y_m);
        if (acc > s0 + 1e-9 && acc < s1 - 1e-9) out.push_back(pts[i]);
    }
    point_at(pts, s1, p, t);
    out.push_back(p);
    return out;
}

}  // namespace extract
}  // namespace ut
