#include "skymask.hpp"

#include <cmath>
#include <vector>

namespace ut::sim {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kRadPerDeg = kPi / 180.0;
}  // namespace

int skymask_bin(double az_deg) {
    double a = std::fmod(az_deg, 360.0);
    if (a < 0.0) a += 360.0;
    int k = static_cast<int>(std::floor(a));
    return k >= Skymask::kBins ? Skymask::kBins - 1 : (k < 0 ? 0 : k);
}

Skymask compute_skymask(const Scene &scene, const Eigen::Vector3d &antenna, double radius_m) {
    Skymask mask;
    const Eigen::Vector2d p(antenna.x(), antenna.y());
    if (scene.inside_building(p)) {
        mask.inside_building = true;
        mask.el_deg.fill(90.0);
        return mask;
    }
    std::vector<int> near;
    scene.facades_near(p, radius_m, &near);
    const auto &facades = scene.facades();
    for (const int fi : near) {
        const Facade &f = facades[static_cast<std::size_t>(fi)];
        const double rise_m = f.height_m - antenna.z();
        if (rise_m <= 0.0) continue;
        // The wall spans less than 180 deg of azimuth (it does not pass through p), so only
        // the bins between its end azimuths can cross it.
        const Eigen::Vector2d da = f.a - p, db = f.b - p;
        double az_a = std::atan2(da.x(), da.y()) / kRadPerDeg;
        double az_b = std::atan2(db.x(), db.y()) / kRadPerDeg;
        double span = az_b - az_a;
        if (span > 180.0) span -= 360.0;
        if (span < -180.0) span += 360.0;
        const double lo = span >= 0.0 ? az_a : az_a + span;
        const double width = std::fabs(span);
        const int first = static_cast<int>(std::floor(lo - 0.5)) - 1;
        const int last = static_cast<int>(std::ceil(lo + width - 0.5)) + 1;
        for (int k = first; k <= last; ++k) {
            const int bin = ((k % Skymask::kBins) + Skymask::kBins) % Skymask::kBins;
            const double az_rad = (bin + 0.5) * kRadPerDeg;
            const Eigen::Vector2d d(std::sin(az_rad), std::cos(az_rad));
            double s_m = 0.0, w = 0.0;
            if (!ray_segment(p, d, f.a, f.b, &s_m, &w) || s_m <= 0.0 || s_m > radius_m) continue;
            const double el = std::atan2(rise_m, s_m) / kRadPerDeg;
            if (el > mask.el_deg[static_cast<std::size_t>(bin)]) mask.el_deg[static_cast<std::size_t>(bin)] = el;
        }
    }
    return mask;
}

bool skymask_los(const Skymask &mask, double az_deg, double el_deg) {
    return el_deg > mask.el_deg[static_cast<std::size_t>(skymask_bin(az_deg))];
}

}  // namespace ut::sim
