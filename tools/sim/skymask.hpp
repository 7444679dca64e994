// Skymask: the elevation of the building edge seen from a point, per 1-degree azimuth bin,
// by casting a horizontal ray per bin against the footprint walls of the simulator's
// scene. Prism buildings make a ray at elevation e blocked exactly when some wall it
// crosses at horizontal distance s rises more than s tan(e) above the antenna, so the
// mask of a bin is the largest atan((h - z) / s) over the walls its ray crosses.
//
// Frame: the scene's (x east, y north, z up, metres). Azimuths clockwise from north.
#pragma once

#include <array>

#include <Eigen/Core>

#include "scene.hpp"

namespace ut::sim {

struct Skymask {
    static constexpr int kBins = 360;
    // Bin k covers azimuths [k, k + 1) deg; its ray is cast at k + 0.5 deg. 0 where no
    // wall rises above the antenna within the radius.
    std::array<double, kBins> el_deg{};
    bool inside_building = false;  // the point lies inside a footprint: every bin is 90
};

// Bin of an azimuth in degrees (any finite value, wrapped to [0, 360)).
int skymask_bin(double az_deg);

// Walls farther than radius_m are ignored (at 500 m a 100 m tower subtends 11 deg).
Skymask compute_skymask(const Scene &scene, const Eigen::Vector3d &antenna, double radius_m = 500.0);

// True when a satellite at (az_deg, el_deg) is above the building edge of its bin.
bool skymask_los(const Skymask &mask, double az_deg, double el_deg);

}  // namespace ut::sim
