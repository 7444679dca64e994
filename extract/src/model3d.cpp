#include "model3d.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace ut {
namespace extract {

namespace {

constexpr double kMinPlanAreaM2 = 0.01;  // below: a vertical surface seen from above

double plan_area(const Model3dRing &v) {
    double a = 0.0;
    for (size_t i = 0, j = v.size() - 1; i < v.size(); j = i++) a += (v[j].x - v[i].x) * (v[j].y + v[i].y);
    return 0.5 * std::fabs(a);
}

double weighted_median(std::vector<std::pair<double, double>> v) {  // (value, weight)
    std::sort(v.begin(), v.end());
    double total = 0.0;
    for (const auto &p : v) total += p.second;
    double run = 0.0;
    for (const auto &p : v) {
        run += p.second;
        if (run >= 0.5 * total) return p.first;
    }
    return v.empty() ? std::numeric_limits<double>::quiet_NaN() : v.back().first;
}

double median(std::vector<double> v) {
    if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double signed_plan_area(const Model3dFootprintRing &r) {
    double a = 0.0;
    for (size_t i = 0, j = r.x.size() - 1; i < r.x.size(); j = i++)
        a += (r.x[j] - r.x[i]) * (r.y[j] + r.y[i]);
    return 0.5 * a;  // > 0: counter-clockwise
}

constexpr double kMinWallM = 0.1;      // shorter footprint edges have no wall of their own
constexpr double kWallSampleM = 0.25;  // the wall's top is sampled this often along it
constexpr int kMinWallSamples = 8;

// The walls of the footprint's edges from the surfaces standing on them (model3d.hpp).
// Along each edge (u from its start, v across it, v > 0 inside the footprint) every
// surface edge with both ends within kOnWallM of the edge's line gives its height over
// the edge's stretch it spans; the wall's top at u is the highest of them (a wall's top
// edge, a roof's eave or verge over it, a tower flush with the facade), and the wall's
// figure the median of that top at samples every kWallSampleM, when at least half the
// edge is covered. The ridge: the highest roof point within the edge's stretch up to
// kRidgeDepthM inside, or the wall's own highest top if higher (a gable's peak).
void add_walls(const std::vector<const std::vector<Model3dRing> *> &tops,
               const std::vector<Model3dRing> &roofs, Model3dBuilding &b) {
    for (const Model3dFootprintRing &r : b.rings) {
        const double inside = signed_plan_area(r) > 0 ? 1.0 : -1.0;
        const size_t n = r.x.size();
        for (size_t i = 0; i < n; ++i) {
            const size_t j = (i + 1) % n;
            const double ax = r.x[i], ay = r.y[i];
            const double len = std::hypot(r.x[j] - ax, r.y[j] - ay);
            if (!(len >= kMinWallM)) continue;
            const double ex = (r.x[j] - ax) / len, ey = (r.y[j] - ay) / len;
            auto u_of = [&](const Model3dPoint &p) { return (p.x - ax) * ex + (p.y - ay) * ey; };
            auto v_of = [&](const Model3dPoint &p) { return inside * ((p.y - ay) * ex - (p.x - ax) * ey); };
            struct Span {
                double u0, z0, u1, z1;
            };
            std::vector<Span> spans;
            for (const auto *group : tops)
                for (const Model3dRing &ring : *group)
                    for (size_t k = 0; k < ring.size(); ++k) {
                        const Model3dPoint &p = ring[k], &q = ring[(k + 1) % ring.size()];
                        if (std::fabs(v_of(p)) > kOnWallM || std::fabs(v_of(q)) > kOnWallM) continue;
                        double u0 = u_of(p), u1 = u_of(q), z0 = p.z, z1 = q.z;
                        if (std::fabs(u1 - u0) < 1e-9) continue;  // vertical: its ends are on other edges
                        if (u1 < u0) std::swap(u0, u1), std::swap(z0, z1);
                        if (u1 < 0.0 || u0 > len) continue;
                        spans.push_back({u0, z0, u1, z1});
                    }
            if (spans.empty()) continue;
            const int samples = std::max(kMinWallSamples, static_cast<int>(std::ceil(len / kWallSampleM)));
            std::vector<double> top;
            double highest = -std::numeric_limits<double>::infinity();
            for (int k = 0; k < samples; ++k) {
                const double u = (k + 0.5) * len / samples;
                double z = -std::numeric_limits<double>::infinity();
                for (const Span &sp : spans)
                    if (u >= sp.u0 && u <= sp.u1)
                        z = std::max(z, sp.z0 + (sp.z1 - sp.z0) * (u - sp.u0) / (sp.u1 - sp.u0));
                if (std::isfinite(z)) top.push_back(z), highest = std::max(highest, z);
            }
            if (2 * top.size() < static_cast<size_t>(samples)) continue;
            Model3dWall w{ax, ay, r.x[j], r.y[j], median(top), highest};
            for (const Model3dRing &ring : roofs)
                for (const Model3dPoint &p : ring) {
                    const double u = u_of(p), v = v_of(p);
                    if (u >= -kOnWallM && u <= len + kOnWallM && v >= -kOnWallM && v <= kRidgeDepthM)
                        w.ridge_z = std::max(w.ridge_z, p.z);
                }
            b.walls.push_back(w);
        }
    }
}

}  // namespace

void add_model3d_building(const std::string &id, bool is_part, double measured_height_m,
                          const Model3dSurfaces &s, Model3dRead *out) {
    const char *what = is_part ? "building part" : "building";
    Model3dBuilding b;
    b.id = id;
    b.is_part = is_part;
    b.measured_height_m = measured_height_m;
    b.from_surfaces = !s.ground.empty() || !s.roof.empty();
    const auto &foot = !s.ground.empty() ? s.ground : (!s.roof.empty() ? s.roof : s.solid);
    for (const Model3dRing &v : foot) {
        if (v.size() < 3 || plan_area(v) < kMinPlanAreaM2) continue;
        Model3dFootprintRing r;
        for (const Model3dPoint &p : v) r.x.push_back(p.x), r.y.push_back(p.y);
        b.rings.push_back(std::move(r));
    }
    if (b.rings.empty()) {
        if (s.solid.empty() && s.wall.empty() && s.ground.empty() && s.roof.empty())
            return;  // e.g. LoD0 only
        ++out->warnings[std::string(what) +
                        ": no ground, roof or solid polygon to make a footprint of (skipped)"];
        return;
    }
    double z_min = std::numeric_limits<double>::infinity(), z_max = -z_min;
    for (const auto *group : {&s.ground, &s.roof, &s.wall, &s.solid})
        for (const Model3dRing &v : *group)
            for (const Model3dPoint &p : v) z_min = std::min(z_min, p.z), z_max = std::max(z_max, p.z);
    if (!s.ground.empty()) {
        std::vector<double> zs;
        for (const Model3dRing &v : s.ground)
            for (const Model3dPoint &p : v) zs.push_back(p.z);
        b.ground_z = median(zs);
    } else {
        b.ground_z = z_min;
    }
    if (!s.roof.empty()) {
        std::vector<std::pair<double, double>> lows;
        double ridge = -std::numeric_limits<double>::infinity();
        for (const Model3dRing &v : s.roof) {
            double low = std::numeric_limits<double>::infinity();
            for (const Model3dPoint &p : v) low = std::min(low, p.z), ridge = std::max(ridge, p.z);
            lows.emplace_back(low, std::max(plan_area(v), kMinPlanAreaM2));
        }
        b.eave_z = weighted_median(lows);
        b.ridge_z = ridge;
    } else {
        b.eave_z = b.ridge_z = z_max;  // LoD1: a flat-topped block
    }
    if (!(b.eave_z - b.ground_z > 0.0)) {
        ++out->warnings[std::string(what) + ": roof not above the ground (skipped)"];
        return;
    }
    add_walls({&s.wall, &s.roof, &s.solid}, s.roof.empty() ? s.solid : s.roof, b);
    // A wall whose top is not above the ground is a modelling error, not a wall: the
    // building's figure stands for it.
    const size_t walls = b.walls.size();
    b.walls.erase(std::remove_if(b.walls.begin(), b.walls.end(),
                                 [&](const Model3dWall &w) { return !(w.eave_z - b.ground_z > 0.0); }),
                  b.walls.end());
    if (b.walls.size() < walls)
        out->warnings[std::string(what) + ": wall top not above the ground (building's eave used)"] +=
            static_cast<long>(walls - b.walls.size());
    out->buildings.push_back(std::move(b));
}

}  // namespace extract
}  // namespace ut
