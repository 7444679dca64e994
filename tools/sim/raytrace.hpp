// Signal paths from a far satellite (a plane wave of direction u) to an antenna among
// prism buildings: the direct ray, specular reflections on facades by the image method
// (one, two and three or more bounces), and knife-edge diffraction over the roof edge
// that blocks the direct ray. Every leg of every path is checked against the whole city.
//
// Frame: local metric x east, y north, z up; ground at z = 0.
#pragma once

#include <complex>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "scene.hpp"

namespace ut::sim {

// A facade material at GNSS L-band: relative permittivity and conductivity, as in
// ITU-R P.2040-1 Table 3 (eps' = a f^b, sigma = c f^d, f in GHz). A perfect conductor
// (metal-coated glass, metal cladding) has conductor = true.
struct Material {
    std::string name = "concrete";
    double eps_a = 5.24, eps_b = 0.0, sigma_c = 0.0462, sigma_d = 0.7822;
    bool conductor = false;
    // Complex relative permittivity eps' - j 17.98 sigma / f at frequency f_hz.
    std::complex<double> permittivity(double f_hz) const;
    // concrete, brick, glass, wood (ITU-R P.2040-1), metal; false for an unknown name.
    static bool by_name(const std::string &name, Material *out);
};

// Fresnel reflection coefficients of a plane wave on a smooth half-space of relative
// permittivity eps at incidence angle theta_i (cos_theta_i = cos of the angle to the
// surface normal): perpendicular (s, TE) and parallel (p, TM) polarisation, with the
// convention r_s = r_p = -1 at grazing and r_p = -r_s at normal incidence.
struct Fresnel {
    std::complex<double> s, p;
};
Fresnel fresnel_coefficients(std::complex<double> eps, double cos_theta_i);
// Circular polarisation after one reflection: a right-hand (RHCP) incident wave leaves as
// co = (r_s + r_p) / 2 of the same hand and cross = (r_s - r_p) / 2 of the opposite hand
// (amplitudes). A perfect conductor is s = -1, p = +1: the hand always flips.
struct CircularReflection {
    double co_power = 0.0, cross_power = 0.0;
};
CircularReflection circular_reflection(const Material &m, double f_hz, double cos_theta_i);

struct TraceOptions {
    int max_bounces = 3;                   // 0 = direct only
    double visible_radius_m = 350;         // facades farther than this never reflect
    int visibility_rays = 720;             // horizontal rays cast to find the facades the antenna sees
    int max_first_mirrors = 48;            // nearest visible facades used as any mirror
    int max_deep_mirrors = 14;             // nearest visible facades used in 3+ bounce sequences
    double wavelength_m = 0.190293672798;  // GPS L1 / Galileo E1
    double max_diffraction_loss_db = 35.0;
    // Facades' material: the Fresnel reflection of every specular bounce, per incidence
    // angle, and its split into the two circular hands (SignalPath::rhcp / lhcp).
    Material material;
    // Diffuse scattering from rough facades (windows, balconies, joints), the effective
    // roughness model (Degli-Esposti et al., IEEE Trans. Antennas Propag. 55(1), 2007):
    // a facade element dA lit at incidence theta_i re-radiates scatter_s^2 of the power it
    // intercepts, into a lobe ((1 + cos psi) / 2)^scatter_lobe around the specular
    // direction normalised over the half-space in front of it; the same roughness takes
    // (1 - S^2) off every specular reflection. Each facade the antenna sees and the sky
    // lights gives one path: the power summed over its patches (at most scatter_patch_m
    // square, above the antenna's horizon, each seeing both the antenna and the sky) and
    // their power-weighted mean delay, which is where an early-minus-late loop settles
    // on a spread of delays narrower than its correlator spacing. Depolarised: half in
    // each hand.
    bool scattering = true;
    double scatter_s = 0.3;
    double scatter_lobe = 3.0;
    double scatter_patch_m = 4.0;
    double max_scatter_loss_db = 40.0;
    // Antenna gain roll-off toward the horizon, (1 - sin el)^2 shape (dB at the horizon),
    // to weight diffuse patches by the elevation they arrive from (the receiver's).
    double antenna_rolloff_db = 13.0;
};

enum class PathKind { direct, reflected, diffracted, scattered };

struct SignalPath {
    PathKind kind = PathKind::direct;
    int bounces = 0;
    double extra_m = 0.0;  // path length minus the direct geometric range
    double loss_db = 0.0;  // diffraction or scattering loss (dB, of the path's total power)
    int facade = -1;       // last mirror or diffracting edge
    // Share of the incident (right-hand) power that arrives right-hand and left-hand
    // polarised after the path's materials (reflections: Fresnel, incoherent per bounce;
    // scattering: loss_db split evenly). The antenna's rejection of the left hand is the
    // receiver's.
    double rhcp = 1.0, lhcp = 0.0;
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
// cos_incidence (optional, count values): cosine of each bounce's angle of incidence.
bool trace_sequence(const Scene &scene, const Eigen::Vector3d &antenna, const Eigen::Vector3d &u,
                    const int *mirrors, int count, double *extra_m, double *cos_incidence = nullptr);

// All paths for one satellite direction u (unit, toward the satellite, u.z > 0).
void trace_satellite(const Scene &scene, const Eigen::Vector3d &antenna, const std::vector<int> &visible,
                     const Eigen::Vector3d &u, const TraceOptions &opt, SatelliteRays *out);

// Normalisation of the scattering lobe ((1 + cos psi) / 2)^alpha over the half-space in
// front of a facade, for a wave incident at theta_i (sr): the integral of the lobe over
// that hemisphere. At normal incidence 4 pi (1 - 2^-(alpha + 1)) / (alpha + 1).
double scatter_lobe_norm_sr(double alpha, double cos_theta_i);

// Fresnel-Kirchhoff knife-edge loss (ITU-R P.526 approximation), dB >= 0, of parameter v.
double knife_edge_loss_db(double v);

}  // namespace ut::sim
