// An independent line-of-sight test against explicit buildings: axis-aligned boxes on flat
// ground, in a local frame (x east, y north, z up, metres). Written for the tests from first
// principles (the slab test of a ray against a box); it shares no code and no formula with
// sdk/trench, and knows nothing of streets, trenches or openings.
#pragma once

#include <cmath>
#include <utility>
#include <vector>

namespace ut_test {

struct Block {
    double x0, y0, x1, y1;  // footprint, x0 < x1, y0 < y1
    double height_m;
};

// True when the ray from (px, py, pz) toward the satellite at (azimuth, elevation), radians,
// meets no block (touching a face or an edge counts as meeting it).
inline bool blocks_los(const std::vector<Block> &blocks, double px, double py, double pz, double sat_azimuth_rad,
                       double sat_elevation_rad) {
    const double d[3] = {std::cos(sat_elevation_rad) * std::sin(sat_azimuth_rad),
                         std::cos(sat_elevation_rad) * std::cos(sat_azimuth_rad), std::sin(sat_elevation_rad)};
    const double p[3] = {px, py, pz};
    for (const Block &b : blocks) {
        const double lo[3] = {b.x0, b.y0, 0.0}, hi[3] = {b.x1, b.y1, b.height_m};
        double t_in = 0.0, t_out = INFINITY;
        bool miss = false;
        for (int k = 0; k < 3 && !miss; ++k) {
            if (std::fabs(d[k]) < 1e-15) {
                miss = p[k] < lo[k] || p[k] > hi[k];
                continue;
            }
            double t0 = (lo[k] - p[k]) / d[k], t1 = (hi[k] - p[k]) / d[k];
            if (t0 > t1) std::swap(t0, t1);
            t_in = std::fmax(t_in, t0);
            t_out = std::fmin(t_out, t1);
            miss = t_in > t_out;
        }
        if (!miss) return false;
    }
    return true;
}

}  // namespace ut_test
