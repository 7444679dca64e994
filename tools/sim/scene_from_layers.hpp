// A building of the extractor's layers (urbantrench/extract/layers.hpp) as the ray tracer's
// scene takes it: the outer ring and the holes in the layers' metric frame, and its height.
// Header-only, for the tools that read a city with the extractor and trace it
// (utrench-sim, utrench-skymask).
#pragma once

#include <utility>
#include <vector>

#include "scene.hpp"
#include "urbantrench/extract/layers.hpp"

namespace ut::sim {

inline Building building_from_layers(const ut::extract::Building &b) {
    Building s;
    const auto ring_of = [](const ut::extract::Ring &points) {
        std::vector<Eigen::Vector2d> ring;
        ring.reserve(points.size());
        for (const auto &p : points) ring.emplace_back(p.x_m, p.y_m);
        return ring;
    };
    s.rings.push_back(ring_of(b.outer));
    for (const auto &hole : b.holes) s.rings.push_back(ring_of(hole));
    s.height_m = b.height_m;
    return s;
}

}  // namespace ut::sim
