// Signal paths from a far satellite (a plane wave of direction u) to an antenna among
// prism buildings: the direct ray, specular reflections on facades by the image method
// (one, two and three or more bounces), and knife-edge diffraction over the roof edge
// that blocks the direct ray. Every leg of every path is checked against the whole city.
//
// Frame: local metric x east, y north, z up; ground at z = 0.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "scene.hpp"

namespace ut::sim {

struct TraceOptions {
    int max_bounces = 3;                   // 0 = direct only
    double visible_radius_m = 350;         // facades farther than this never reflect
    int visibility_rays = 720;             // horizontal rays cast to find the facades the antenna sees
    int max_first_mirrors = 48;            // nearest visible facades used as any mirror
    int max_deep_mirrors = 14;             // nearest visible facades used in 3+ bounce sequences
    double wavelength_m = 0.190293672798;  // GPS L1 / Galileo E1
    double max_diffraction_loss_db = 35.0;
    // Diffuse scattering from rough facades (windows, balconies): a weak path from any
    // sunlit facade the antenna sees. Loss = scatter_loss_db at 10 m, +20 log10(d / 10 m),
    // plus a directive lobe around the specular direction (exponent scatter_lobe).
    bool scattering = true;
    double scatter_loss_db = 8.0;
    double scatter_lobe = 3.0;
    double max_scatter_loss_db = 40.0;
};

enum class PathKind { direct, reflected, diffracted, scattered };

struct SignalPath {
    PathKind kind = PathKind::direct;
    int bounces = 0;
    double extra_m = 0.0;  // path length minus the direct geometric range
    double loss_db = 0.0;  // diffraction loss; bounce losses are the receiver model's
    int facade = -1;       // last mirror or diffracting edge
};

struct SatelliteRays {
    bool direct_visible = false;
    bool has_diffraction = false;
    SignalPath diffraction;
    std::vector<SignalPath> reflections;  // every valid specular path found, any order
    std::vector<SignalPath> scattered;    // at most one per facade
};

// Facades the antenna can see (nearest first), facing it, taller than the antenna.
void visible_facades(const Scene &scene, const Eigen::Vector3d &antenna, const TraceOptions &opt,
                     std::vector<int> *out);

// One mirror sequence, nearest the antenna first. Returns false unless every reflection
// point lies on its finite facade below the roof and no leg is blocked.
bool trace_sequence(const Scene &scene, const Eigen::Vector3d &antenna, const Eigen::Vector3d &u,
                    const int *mirrors, int count, double *extra_m);

// All paths for one satellite direction u (unit, toward the satellite, u.z > 0).
void trace_satellite(const Scene &scene, const Eigen::Vector3d &antenna, const std::vector<int> &visible,
                     const Eigen::Vector3d &u, const TraceOptions &opt, SatelliteRays *out);

// Fresnel-Kirchhoff knife-edge loss (ITU-R P.526 approximation), dB >= 0, of parameter v.
double knife_edge_loss_db(double v);

}  // namespace ut::sim
