#include "stats.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ut::replay {

double percentile(std::vector<double> values, double p) {
    if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
    std::sort(values.begin(), values.end());
    const double pos = std::clamp(p, 0.0, 100.0) / 100.0 * static_cast<double>(values.size() - 1);
    const auto lo = static_cast<std::size_t>(std::floor(pos));
    const std::size_t hi = std::min(lo + 1, values.size() - 1);
    const double w = pos - static_cast<double>(lo);
    return values[lo] * (1.0 - w) + values[hi] * w;
}

void ModeStats::add_bounds(const double pl_m[5], double err_h, double err_u, double err_3d) {
    const double err[5] = {err_h, std::fabs(err_u), err_h, std::fabs(err_u), err_3d};
    for (int i = 0; i < 5; ++i) {
        if (!std::isfinite(pl_m[i]) || !std::isfinite(err[i])) continue;
        ++bounded_checks[i];
        if (pl_m[i] < err[i]) ++bound_failures[i];
        if (pl_m[i] < alert_limit_m) {
            ++pl_below_alert[i];
            if (err[i] >= alert_limit_m) ++hazardous[i];
        }
    }
    if (std::isfinite(err_h)) max_error_h_ok_m = std::fmax(max_error_h_ok_m, err_h);
}

}  // namespace ut::replay
