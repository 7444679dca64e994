// Shared by the map tests: a per-test temporary folder and a few hand-placed arcs.
#pragma once

#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "common/temp_dir.hpp"
#include "map/gpkg_test_writer.hpp"
#include "urbantrench/ut.h"

namespace ut_test {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kA_m = 6378137.0;
inline constexpr double kE2 = 6.69437999014e-3;

// Radii of curvature written out here rather than taken from the SDK.
inline double meridian_radius_m(double lat_deg) {
    const double s = std::sin(lat_deg * kPi / 180.0);
    return kA_m * (1.0 - kE2) / std::pow(1.0 - kE2 * s * s, 1.5);
}
inline double normal_radius_m(double lat_deg) {
    const double s = std::sin(lat_deg * kPi / 180.0);
    return kA_m / std::sqrt(1.0 - kE2 * s * s);
}
// Longitude step for an eastward distance along the parallel at lat_deg.
inline double east_deg(double lat_deg, double metres) {
    return metres / (normal_radius_m(lat_deg) * std::cos(lat_deg * kPi / 180.0)) * 180.0 / kPi;
}
inline double north_deg(double lat_deg, double metres) {
    return metres / meridian_radius_m(lat_deg) * 180.0 / kPi;
}

// TempDir: tests/common/temp_dir.hpp (this header is in namespace ut_test too).

// A map of random polylines around Helsinki: the geometry is arbitrary, only the
// answers computed from it matter.
inline std::vector<TestArc> random_arcs(int count, uint64_t seed, double centre_lat_deg,
                                        double centre_lon_deg, double half_extent_m) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> pos(-half_extent_m, half_extent_m);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::vector<TestArc> arcs;
    for (int i = 0; i < count; ++i) {
        TestArc a;
        a.arc_id = 1000 + 7 * i;
        a.source_id = 500000 + i;
        double x = pos(rng), y = pos(rng);
        double heading = unit(rng) * 2 * kPi;
        const int n = 2 + static_cast<int>(unit(rng) * 5);
        for (int k = 0; k < n; ++k) {
            a.points.push_back({centre_lon_deg + east_deg(centre_lat_deg, x),
                                centre_lat_deg + north_deg(centre_lat_deg, y)});
            const double step = 20.0 + 130.0 * unit(rng);
            heading += (unit(rng) - 0.5) * 1.4;
            x += step * std::sin(heading);
            y += step * std::cos(heading);
        }
        a.w_left_m = 3.0 + unit(rng) * 20.0;
        a.w_right_m = 3.0 + unit(rng) * 20.0;
        a.h_left_m = unit(rng) * 40.0;
        a.h_right_m = unit(rng) * 40.0;
        arcs.push_back(a);
    }
    return arcs;
}

// The ut_arc view of the tests' arcs; vertices in `storage` (one vector per arc).
inline std::vector<ut_arc> to_ut_arcs(const std::vector<TestArc> &arcs, std::vector<std::vector<double>> *storage) {
    storage->clear();
    for (const TestArc &a : arcs) {
        std::vector<double> v;
        for (const auto &p : a.points) {
            v.push_back(p.lon_deg);
            v.push_back(p.lat_deg);
        }
        storage->push_back(v);
    }
    std::vector<ut_arc> out;
    for (size_t i = 0; i < arcs.size(); ++i) {
        const TestArc &a = arcs[i];
        ut_arc u;
        std::memset(&u, 0, sizeof u);
        u.arc_id = a.arc_id;
        u.source_id = a.source_id;
        u.trench = {a.w_left_m, a.w_right_m, a.h_left_m, a.h_right_m};
        u.coverage_left = a.coverage_left;
        u.coverage_right = a.coverage_right;
        u.w_left_spread_m = a.w_left_spread_m;
        u.w_right_spread_m = a.w_right_spread_m;
        u.h_left_spread_m = a.h_left_spread_m;
        u.h_right_spread_m = a.h_right_spread_m;
        u.lon_lat_deg = (*storage)[i].data();
        u.num_vertices = static_cast<uint32_t>(a.points.size());
        out.push_back(u);
    }
    return out;
}

}  // namespace ut_test
