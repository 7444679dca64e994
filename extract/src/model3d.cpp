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
    out->buildings.push_back(std::move(b));
}

}  // namespace extract
}  // namespace ut
