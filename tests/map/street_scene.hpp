// The three streets of the firmware's map tests (firmware/map_epoch_test.cpp,
// firmware/blob_epoch_test.cpp) and of the host test that writes the firmware's blob
// (tests/map/map_blob_firmware_test.cpp): the synthetic street of tests/solve (8 / 10 m to the
// facades, 22 / 18 m high, at azimuth 35 deg through the truth, five vertices over 400 m), a
// parallel street 90 m to its left with other widths, and a cross street meeting the main one
// 150 m ahead on its right, as ut_arcs; and the main street's opening onto the cross street.
#pragma once

#include <cmath>
#include <cstdint>

#include "solve/synthetic.hpp"
#include "urbantrench/ut.h"

namespace ut_test {

// A street as its centreline: n points from s0 to s1 metres along azimuth_deg from the point
// (origin_e, origin_n) east and north of the truth in the truth's tangent plane, as lon, lat pairs.
inline void street_points(const Scene &sc, double origin_e, double origin_n, double azimuth_deg, double s0,
                          double s1, int n, double *lon_lat) {
    const Eigen::Vector3d truth = llh_to_ecef(sc.lat_deg, sc.lon_deg, 0.0);
    const Eigen::Matrix3d enu = enu_basis(sc.lat_deg, sc.lon_deg);
    const double a = azimuth_deg * kDeg;
    for (int i = 0; i < n; ++i) {
        const double s = s0 + (s1 - s0) * i / (n - 1);
        const Eigen::Vector3d p_enu(origin_e + s * std::sin(a), origin_n + s * std::cos(a), 0.0);
        ecef_to_latlon(truth + enu.transpose() * p_enu, &lon_lat[2 * i + 1], &lon_lat[2 * i]);
    }
}

inline ut_arc street_arc(int64_t id, double wl, double wr, double hl, double hr, const double *points, uint32_t n) {
    ut_arc a{};
    a.arc_id = id;
    a.trench = {wl, wr, hl, hr};
    a.coverage_left = a.coverage_right = 1.0;
    a.lon_lat_deg = points;
    a.num_vertices = n;
    return a;
}

struct StreetScene {
    double main_street[2 * 5], parallel_street[2 * 4], cross_street[2 * 3];
    ut_arc arcs[3];  // parallel (7), main (3), cross (11): not in arc_id order
    // The main street's right side opens onto the cross street: 350 m from its first vertex
    // (200 m behind the truth's foot), +-7 m (the cross street's widths).
    static constexpr int64_t kOpeningArc = 3;
    static constexpr int32_t kOpeningSide = -1;
    static constexpr double kOpeningStart_m = 343.0, kOpeningEnd_m = 357.0;
};

// The scene's streets for the truth's lateral offset sc.lateral_offset_m (the main axis passes
// that far to the antenna's right).
inline void make_street_scene(const Scene &sc, StreetScene *out) {
    const double az = sc.street_azimuth_deg * kDeg;
    const double offset = sc.lateral_offset_m;
    // The left normal in east, north.
    const double left_e = -std::cos(az), left_n = std::sin(az);
    const double axis_e = -offset * left_e, axis_n = -offset * left_n;
    street_points(sc, axis_e, axis_n, sc.street_azimuth_deg, -200.0, 200.0, 5, out->main_street);
    street_points(sc, axis_e + 90.0 * left_e, axis_n + 90.0 * left_n, sc.street_azimuth_deg, -150.0, 150.0, 4,
                  out->parallel_street);
    // From the main street's point 150 m ahead, 80 m to the right.
    street_points(sc, axis_e + 150.0 * std::sin(az), axis_n + 150.0 * std::cos(az), sc.street_azimuth_deg + 90.0, 0.0,
                  80.0, 3, out->cross_street);
    out->arcs[0] = street_arc(7, 5.0, 6.0, 12.0, 10.0, out->parallel_street, 4);
    out->arcs[1] = street_arc(3, sc.walls.w_left_m, sc.walls.w_right_m, sc.walls.h_left_m, sc.walls.h_right_m,
                              out->main_street, 5);
    out->arcs[2] = street_arc(11, 7.0, 7.0, 15.0, 15.0, out->cross_street, 3);
}

}  // namespace ut_test
