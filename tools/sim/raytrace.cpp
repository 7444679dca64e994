#include "raytrace.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace ut::sim {

namespace {

constexpr double kLegEpsilonM = 1e-6;
// Reflection points this close to a facade end are treated as missing the mirror, so a
// ray through a shared corner never counts as reflected by either neighbour.
constexpr double kCornerMarginM = 1e-4;

Eigen::Vector2d reflect_h(const Eigen::Vector2d &v, const Eigen::Vector2d &n) {
    return v - 2.0 * v.dot(n) * n;
}

constexpr double kPi = 3.14159265358979323846;
constexpr double kSpeedOfLightMS = 299792458.0;

// The lobe's normalisation tabulated over cos(theta_i) in [0, 1] for one exponent, per
// thread (a pure function of alpha, so the table never depends on which thread asks).
double lobe_norm_cached(double alpha, double cos_theta_i) {
    constexpr int kN = 64;
    thread_local double table_alpha = std::numeric_limits<double>::quiet_NaN();
    thread_local std::array<double, kN + 1> table{};
    if (!(table_alpha == alpha)) {
        for (int i = 0; i <= kN; ++i) table[i] = scatter_lobe_norm_sr(alpha, static_cast<double>(i) / kN);
        table_alpha = alpha;
    }
    const double x = std::clamp(cos_theta_i, 0.0, 1.0) * kN;
    const int i = std::min(kN - 1, static_cast<int>(x));
    return table[i] + (x - i) * (table[i + 1] - table[i]);
}

}  // namespace

std::complex<double> Material::permittivity(double f_hz) const {
    const double f_ghz = f_hz / 1e9;
    const double eps_r = eps_a * std::pow(f_ghz, eps_b);
    const double sigma = sigma_c * std::pow(f_ghz, sigma_d);
    return {eps_r, -17.98 * sigma / f_ghz};
}

bool Material::by_name(const std::string &name, Material *out) {
    // ITU-R P.2040-1 (07/2015) Table 3.
    Material m;
    m.name = name;
    if (name == "concrete") {
        m.eps_a = 5.24, m.eps_b = 0.0, m.sigma_c = 0.0462, m.sigma_d = 0.7822;
    } else if (name == "brick") {
        m.eps_a = 3.91, m.eps_b = 0.0, m.sigma_c = 0.0238, m.sigma_d = 0.16;
    } else if (name == "glass") {
        m.eps_a = 6.31, m.eps_b = 0.0, m.sigma_c = 0.0036, m.sigma_d = 1.3394;
    } else if (name == "wood") {
        m.eps_a = 1.99, m.eps_b = 0.0, m.sigma_c = 0.0047, m.sigma_d = 1.0718;
    } else if (name == "metal") {
        m.eps_a = 1.0, m.eps_b = 0.0, m.sigma_c = 1e7, m.sigma_d = 0.0;
        m.conductor = true;
    } else {
        return false;
    }
    *out = m;
    return true;
}

Fresnel fresnel_coefficients(std::complex<double> eps, double cos_theta_i) {
    const double c = std::clamp(cos_theta_i, 0.0, 1.0);
    const std::complex<double> root = std::sqrt(eps - (1.0 - c * c));
    Fresnel f;
    f.s = (c - root) / (c + root);
    f.p = (eps * c - root) / (eps * c + root);
    return f;
}

CircularReflection circular_reflection(const Material &m, double f_hz, double cos_theta_i) {
    Fresnel f;
    if (m.conductor) {
        f.s = -1.0;
        f.p = 1.0;
    } else {
        f = fresnel_coefficients(m.permittivity(f_hz), cos_theta_i);
    }
    CircularReflection r;
    r.co_power = std::norm(0.5 * (f.s + f.p));
    r.cross_power = std::norm(0.5 * (f.s - f.p));
    return r;
}

double scatter_lobe_norm_sr(double alpha, double cos_theta_i) {
    // Facade normal z; the specular direction at theta_i from it in the x-z plane.
    const double ci = std::clamp(cos_theta_i, 0.0, 1.0), si = std::sqrt(1.0 - ci * ci);
    // dOmega = d(cos theta) d(phi): midpoints in cos theta, exact for an isotropic lobe.
    constexpr int kT = 90, kP = 180;
    double sum = 0.0;
    for (int i = 0; i < kT; ++i) {
        const double ct = (i + 0.5) / kT, st = std::sqrt(1.0 - ct * ct);
        for (int j = 0; j < kP; ++j) {
            const double ph = (j + 0.5) * (2.0 * kPi / kP);
            const double cos_psi = st * std::cos(ph) * si + ct * ci;
            sum += std::pow(0.5 * (1.0 + cos_psi), alpha);
        }
    }
    return sum * (1.0 / kT) * (2.0 * kPi / kP);
}

double knife_edge_loss_db(double v) {
    if (v <= -0.78) return 0.0;
    const double x = v - 0.1;
    return 6.9 + 20.0 * std::log10(std::sqrt(x * x + 1.0) + x);
}

void visible_facades(const Scene &scene, const Eigen::Vector3d &antenna, const TraceOptions &opt,
                     std::vector<int> *out) {
    out->clear();
    if (scene.empty() || opt.visibility_rays <= 0) return;
    const Eigen::Vector2d o = antenna.head<2>();
    std::vector<std::pair<double, int>> seen;
    for (int k = 0; k < opt.visibility_rays; ++k) {
        const double a = 2.0 * 3.14159265358979323846 * (k + 0.5) / opt.visibility_rays;
        const Eigen::Vector2d d(std::sin(a), std::cos(a));
        // A low building does not hide the taller facade behind it, so keep walking past
        // each hit while the next facade is taller than everything in front.
        double beyond = 0.0;
        double tallest = antenna.z();
        for (int layer = 0; layer < 3; ++layer) {
            const RayHit h = scene.first_facing(o, d, opt.visible_radius_m, tallest, beyond);
            if (!h.hit) break;
            seen.emplace_back(h.s_m, h.facade);
            tallest = scene.facades()[h.facade].height_m;
            beyond = h.s_m + 1e-6;
        }
    }
    std::sort(seen.begin(), seen.end(), [](const auto &x, const auto &y) {
        return x.second != y.second ? x.second < y.second : x.first < y.first;
    });
    // Keep each facade once at its nearest sighting, then order by distance.
    std::vector<std::pair<double, int>> uniq;
    for (const auto &s : seen)
        if (uniq.empty() || uniq.back().second != s.second) uniq.push_back(s);
    std::sort(uniq.begin(), uniq.end());
    for (const auto &s : uniq) out->push_back(s.second);
}

bool trace_sequence(const Scene &scene, const Eigen::Vector3d &antenna, const Eigen::Vector3d &u,
                    const int *mirrors, int count, double *extra_m, double *cos_incidence) {
    const std::vector<Facade> &facades = scene.facades();
    const double horiz = std::hypot(u.x(), u.y());
    if (horiz < 1e-9 || count <= 0) return false;
    const double slope = u.z() / horiz;
    const double leg_scale = std::sqrt(1.0 + slope * slope);  // 3D length per horizontal metre
    // Unfolding: the first leg leaves the antenna in u mirrored by the last facade, then
    // by the one before, ... by the first.
    Eigen::Vector2d d(u.x() / horiz, u.y() / horiz);
    if (d.dot(facades[mirrors[count - 1]].normal) <= 0.0) return false;  // sky behind the last wall
    for (int i = count - 1; i >= 0; --i) d = reflect_h(d, facades[mirrors[i]].normal);
    Eigen::Vector3d pos = antenna;
    double legs_m = 0.0;
    int previous = -1;
    for (int i = 0; i < count; ++i) {
        const Facade &f = facades[mirrors[i]];
        if (d.dot(f.normal) >= 0.0) return false;  // would hit the wall from inside
        // A vertical wall: the 3D leg meets its normal at cos = |d.n| cos(el).
        if (cos_incidence) cos_incidence[i] = -d.dot(f.normal) / leg_scale;
        double s, w;
        if (!ray_segment(pos.head<2>(), d, f.a, f.b, &s, &w)) return false;
        const double along_m = w * f.length_m;
        if (along_m < kCornerMarginM || along_m > f.length_m - kCornerMarginM) return false;
        if (s <= kLegEpsilonM) return false;
        const double z = pos.z() + slope * s;
        if (z >= f.height_m) return false;  // passes over the roof
        if (scene.blocked(pos, d, slope, kLegEpsilonM, s - kLegEpsilonM, previous)) return false;
        pos = Eigen::Vector3d(pos.x() + d.x() * s, pos.y() + d.y() * s, z);
        legs_m += s * leg_scale;
        d = reflect_h(d, f.normal);
        previous = mirrors[i];
    }
    if (scene.blocked(pos, d, slope, kLegEpsilonM, std::numeric_limits<double>::infinity(), previous))
        return false;
    *extra_m = legs_m - (pos - antenna).dot(u);
    return true;
}

void trace_satellite(const Scene &scene, const Eigen::Vector3d &antenna, const std::vector<int> &visible,
                     const Eigen::Vector3d &u, const TraceOptions &opt, SatelliteRays *out) {
    out->reflections.clear();
    out->scattered.clear();
    out->has_diffraction = false;
    const double horiz = std::hypot(u.x(), u.y());
    if (horiz < 1e-9) {
        out->direct_visible = true;
        return;
    }
    const Eigen::Vector2d dh(u.x() / horiz, u.y() / horiz);
    const double slope = u.z() / horiz;
    const double inf = std::numeric_limits<double>::infinity();
    out->direct_visible = !scene.blocked(antenna, dh, slope, 0.0, inf);
    if (!out->direct_visible) {
        const Scene::Obstruction ob = scene.worst_obstruction(antenna, dh, slope, inf);
        if (ob.facade >= 0) {
            // The knife edge sits at the roof where the blocked ray passes under it; the
            // clearance perpendicular to the ray is the height deficit times cos(el).
            const double cos_el = horiz;
            const double slant_m = ob.s_m * std::sqrt(1.0 + slope * slope);
            const double v = ob.deficit_m * cos_el * std::sqrt(2.0 / (opt.wavelength_m * slant_m));
            // Each further building the ray crosses adds its own edge; a plain 3 dB each
            // stands in for a full multi-edge (Deygout) construction.
            const int extra_buildings = std::max(0, ob.count - 1);
            const double loss = knife_edge_loss_db(v) + 3.0 * extra_buildings;
            if (loss <= opt.max_diffraction_loss_db) {
                const Eigen::Vector3d q(antenna.x() + dh.x() * ob.s_m, antenna.y() + dh.y() * ob.s_m,
                                        scene.facades()[ob.facade].height_m);
                const Eigen::Vector3d pq = q - antenna;
                out->has_diffraction = true;
                out->diffraction.kind = PathKind::diffracted;
                out->diffraction.bounces = 0;
                out->diffraction.extra_m = pq.norm() - pq.dot(u);
                out->diffraction.loss_db = loss;
                out->diffraction.facade = ob.facade;
            }
        }
    }
    if (visible.empty()) return;
    const std::vector<Facade> &facades = scene.facades();
    const int n1 = std::min<int>(static_cast<int>(visible.size()), opt.max_first_mirrors);
    const double f_hz = kSpeedOfLightMS / opt.wavelength_m;
    const double s2 = opt.scattering ? std::clamp(opt.scatter_s, 0.0, 1.0) * std::clamp(opt.scatter_s, 0.0, 1.0) : 0.0;
    if (opt.scattering && s2 > 0.0) {
        // Antenna gain of an arrival at elevation e relative to the satellite's own.
        const double sin_sat = u.z();
        const double gain_sat_db = -opt.antenna_rolloff_db * (1.0 - sin_sat) * (1.0 - sin_sat);
        const double patch = std::max(0.5, opt.scatter_patch_m);
        for (int i = 0; i < n1; ++i) {
            const int fi = visible[i];
            const Facade &f = facades[fi];
            const double lit = dh.dot(f.normal);
            if (lit <= 0.0) continue;  // the satellite does not light this facade
            const double cos_i = lit * horiz;
            const double norm_sr = lobe_norm_cached(opt.scatter_lobe, cos_i);
            // The specular direction off this facade (3D, away from it).
            const Eigen::Vector3d spec(-u.x() + 2.0 * lit * horiz * f.normal.x(),
                                       -u.y() + 2.0 * lit * horiz * f.normal.y(), -u.z());
            const double z0 = antenna.z();  // arrivals from below the antenna's horizon: screened
            if (f.height_m <= z0 + 1e-3) continue;
            // At most 16 x 8 patches: a long or tall facade gets larger ones.
            const int nu = std::clamp(static_cast<int>(std::ceil(f.length_m / patch)), 1, 16);
            const int nz = std::clamp(static_cast<int>(std::ceil((f.height_m - z0) / patch)), 1, 8);
            const double du = f.length_m / nu, dz = (f.height_m - z0) / nz;
            double power = 0.0, power_delay = 0.0;
            for (int a = 0; a < nu; ++a) {
                const Eigen::Vector2d q2 = f.a + f.dir * ((a + 0.5) * du) + f.normal * 1e-6;
                const Eigen::Vector2d to_q = q2 - antenna.head<2>();
                const double s_q = to_q.norm();
                if (s_q < 0.5) continue;
                const Eigen::Vector2d dq = to_q / s_q;
                const double facing = -dq.dot(f.normal);  // cos of the arrival's azimuth off the normal
                if (facing <= 0.0) continue;
                for (int b = 0; b < nz; ++b) {
                    const double z = z0 + (b + 0.5) * dz;
                    const Eigen::Vector3d q(q2.x(), q2.y(), z);
                    const Eigen::Vector3d aq = antenna - q;
                    const double r = aq.norm();
                    if (scene.blocked(antenna, dq, (z - z0) / s_q, kLegEpsilonM, s_q - 1e-3, fi)) continue;
                    if (scene.blocked(q, dh, slope, kLegEpsilonM, inf, fi)) continue;
                    const double cos_psi = std::clamp(spec.dot(aq / r), -1.0, 1.0);
                    const double lobe = std::pow(0.5 * (1.0 + cos_psi), opt.scatter_lobe) / norm_sr;
                    const double sin_arr = (z - z0) / r;
                    const double gain_db = -opt.antenna_rolloff_db * (1.0 - sin_arr) * (1.0 - sin_arr) - gain_sat_db;
                    // Power of the patch relative to the direct wave's: S^2 of what it
                    // intercepts (cos theta_i dA), spread by the lobe, over r^2.
                    const double p = s2 * cos_i * du * dz * lobe / (r * r) * std::pow(10.0, gain_db / 10.0);
                    power += p;
                    power_delay += p * (r + aq.dot(u));
                }
            }
            if (!(power > 0.0)) continue;
            const double loss = -10.0 * std::log10(power);
            if (loss > opt.max_scatter_loss_db) continue;
            SignalPath sp;
            sp.kind = PathKind::scattered;
            sp.bounces = 1;
            sp.extra_m = power_delay / power;
            sp.loss_db = loss;
            sp.facade = fi;
            sp.rhcp = 0.5 * power;
            sp.lhcp = 0.5 * power;
            out->scattered.push_back(sp);
        }
    }
    if (opt.max_bounces <= 0) return;

    const int n3 = std::min<int>(n1, opt.max_deep_mirrors);
    // Facades whose outer side faces the sky direction can be the last mirror.
    std::vector<char> can_be_last(static_cast<size_t>(n1));
    for (int i = 0; i < n1; ++i) can_be_last[i] = dh.dot(facades[visible[i]].normal) > 0.0;
    auto add = [&](const int *seq, int count) {
        double extra, cos_inc[8];
        if (!trace_sequence(scene, antenna, u, seq, count, &extra, cos_inc)) return;
        SignalPath p;
        p.kind = PathKind::reflected;
        p.bounces = count;
        p.extra_m = extra;
        p.facade = seq[count - 1];
        // Each bounce in the order the wave meets them (last mirror first): the hands mix
        // by the Fresnel co- and cross-polar powers (incoherently), and the facade's
        // roughness keeps 1 - S^2 of the power specular.
        double rh = 1.0, lh = 0.0;
        for (int k = count - 1; k >= 0; --k) {
            const CircularReflection cr = circular_reflection(opt.material, f_hz, cos_inc[k]);
            const double r2 = (rh * cr.co_power + lh * cr.cross_power) * (1.0 - s2);
            const double l2 = (rh * cr.cross_power + lh * cr.co_power) * (1.0 - s2);
            rh = r2;
            lh = l2;
        }
        p.rhcp = rh;
        p.lhcp = lh;
        p.loss_db = -10.0 * std::log10(std::max(rh + lh, 1e-30));
        out->reflections.push_back(p);
    };
    int seq[8];
    for (int i = 0; i < n1; ++i) {
        if (!can_be_last[i]) continue;
        seq[0] = visible[i];
        add(seq, 1);
    }
    if (opt.max_bounces >= 2) {
        for (int i = 0; i < n1; ++i)
            for (int j = 0; j < n1; ++j) {
                if (i == j || !can_be_last[j]) continue;
                seq[0] = visible[i];
                seq[1] = visible[j];
                add(seq, 2);
            }
    }
    // Deeper sequences over the nearest walls only: in a canyon the extra bounces are the
    // two street facades again, and the search stays bounded.
    for (int depth = 3; depth <= std::min(opt.max_bounces, 6); ++depth) {
        std::vector<int> idx(static_cast<size_t>(depth), 0);
        for (;;) {
            bool ok = can_be_last[idx[depth - 1]];
            for (int k = 1; ok && k < depth; ++k) ok = idx[k] != idx[k - 1];
            if (ok) {
                for (int k = 0; k < depth; ++k) seq[k] = visible[idx[k]];
                add(seq, depth);
            }
            int k = depth - 1;
            while (k >= 0 && ++idx[k] == n3) idx[k--] = 0;
            if (k < 0) break;
        }
    }
}

}  // namespace ut::sim
