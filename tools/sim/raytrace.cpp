#include "raytrace.hpp"

#include <algorithm>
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

}  // namespace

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
                    const int *mirrors, int count, double *extra_m) {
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
    if (opt.scattering) {
        const Eigen::Vector2d p2 = antenna.head<2>();
        for (int i = 0; i < n1; ++i) {
            const int fi = visible[i];
            const Facade &f = facades[fi];
            if (dh.dot(f.normal) <= 0.0) continue;  // the satellite does not light this facade
            const double margin = std::min(0.5, 0.25 * f.length_m);
            const double w = std::clamp((p2 - f.a).dot(f.dir), margin, f.length_m - margin);
            const Eigen::Vector2d q2 = f.a + f.dir * w + f.normal * 1e-6;
            const Eigen::Vector2d to_q = q2 - p2;
            const double s_q = to_q.norm();
            if (s_q < 0.5) continue;
            const Eigen::Vector2d dq = to_q / s_q;
            // Lowest point of the facade that both sees the antenna and sees the sky.
            for (double frac : {0.0, 0.5, 0.95}) {
                const double z = antenna.z() + frac * (f.height_m - antenna.z());
                if (z >= f.height_m) break;
                if (scene.blocked(antenna, dq, (z - antenna.z()) / s_q, kLegEpsilonM, s_q - 1e-3, fi))
                    continue;
                const Eigen::Vector3d q(q2.x(), q2.y(), z);
                if (scene.blocked(q, dh, slope, kLegEpsilonM, inf, fi)) continue;
                const Eigen::Vector3d pq = q - antenna;
                const double d = pq.norm();
                const Eigen::Vector3d spec(-u.x() + 2.0 * dh.dot(f.normal) * horiz * f.normal.x(),
                                           -u.y() + 2.0 * dh.dot(f.normal) * horiz * f.normal.y(), -u.z());
                const double cos_psi = std::clamp(spec.dot(-pq / d), -1.0, 1.0);
                const double lobe_db = std::min(
                    25.0, -10.0 * opt.scatter_lobe * std::log10(std::max(1e-6, 0.5 * (1.0 + cos_psi))));
                const double loss =
                    opt.scatter_loss_db + 20.0 * std::log10(std::max(d, 10.0) / 10.0) + lobe_db;
                if (loss > opt.max_scatter_loss_db) break;
                SignalPath sp;
                sp.kind = PathKind::scattered;
                sp.bounces = 1;
                sp.extra_m = d - pq.dot(u);
                sp.loss_db = loss;
                sp.facade = fi;
                out->scattered.push_back(sp);
                break;
            }
        }
    }
    if (opt.max_bounces <= 0) return;

    const int n3 = std::min<int>(n1, opt.max_deep_mirrors);
    // Facades whose outer side faces the sky direction can be the last mirror.
    std::vector<char> can_be_last(static_cast<size_t>(n1));
    for (int i = 0; i < n1; ++i) can_be_last[i] = dh.dot(facades[visible[i]].normal) > 0.0;
    auto add = [&](const int *seq, int count) {
        double extra;
        if (!trace_sequence(scene, antenna, u, seq, count, &extra)) return;
        SignalPath p;
        p.kind = PathKind::reflected;
        p.bounces = count;
        p.extra_m = extra;
        p.facade = seq[count - 1];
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
