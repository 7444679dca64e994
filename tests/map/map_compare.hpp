// Two maps that must answer alike (a GeoPackage and the blob made of it, arcs and their blob):
// every query at a grid of points, every arc's openings, and ut_solve on synthetic epochs.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <cstring>
#include <vector>

#include "map/map_test_util.hpp"
#include "solve/synthetic.hpp"
#include "urbantrench/ut.h"

namespace ut_test {

// Every answer of two maps at a grid of points over the city and around it: the statuses,
// the candidates (memcmp), the openings of each arc.
inline void expect_same_answers(const ut_map *a, const ut_map *b, const std::vector<TestArc> &arcs, double lat0,
                                double lon0, double half_m, size_t min_arcs_with_openings) {
    ut_map_info ia, ib;
    ASSERT_EQ(ut_map_info_get(a, &ia), UT_OK);
    ASSERT_EQ(ut_map_info_get(b, &ib), UT_OK);
    EXPECT_EQ(std::memcmp(&ia, &ib, sizeof ia), 0);
    int found = 0;
    for (int iy = 0; iy < 70; ++iy)
        for (int ix = 0; ix < 70; ++ix) {
            const double lat = lat0 + north_deg(lat0, -half_m + 2.0 * half_m * iy / 69.0);
            const double lon = lon0 + east_deg(lat0, -half_m + 2.0 * half_m * ix / 69.0);
            const double heading = (ix + iy) % 3 == 0 ? NAN : 7.0 * ix + 3.0 * iy;
            ut_match ma[8], mb[8];
            size_t na = 0, nb = 0;
            const ut_status sa = ut_map_candidates(a, lat, lon, heading, 45.0, ma, 8, &na);
            const ut_status sb = ut_map_candidates(b, lat, lon, heading, 45.0, mb, 8, &nb);
            ASSERT_EQ(sa, sb) << ix << "," << iy;
            ASSERT_EQ(na, nb);
            ASSERT_EQ(std::memcmp(ma, mb, na * sizeof(ut_match)), 0) << ix << "," << iy;
            ut_match one_a, one_b;
            ASSERT_EQ(ut_map_match(a, lat, lon, heading, 45.0, &one_a), ut_map_match(b, lat, lon, heading, 45.0, &one_b));
            if (sa == UT_OK) {
                EXPECT_EQ(std::memcmp(&one_a, &one_b, sizeof one_a), 0);
            }
            found += sa == UT_OK;
        }
    EXPECT_GT(found, 700);
    size_t with_openings = 0;
    for (const TestArc &t : arcs) {
        ut_opening oa[UT_MAX_OPENINGS_PER_ARC], ob[UT_MAX_OPENINGS_PER_ARC];
        size_t na = 0, nb = 0;
        ASSERT_EQ(ut_map_openings(a, t.arc_id, oa, UT_MAX_OPENINGS_PER_ARC, &na), UT_OK);
        ASSERT_EQ(ut_map_openings(b, t.arc_id, ob, UT_MAX_OPENINGS_PER_ARC, &nb), UT_OK);
        ASSERT_EQ(na, nb) << t.arc_id;
        EXPECT_EQ(std::memcmp(oa, ob, na * sizeof(ut_opening)), 0) << t.arc_id;
        with_openings += na > 0;
    }
    EXPECT_GE(with_openings, min_arcs_with_openings);
}

// A solution's numbers, bit for bit (the padding-free run from ecef_m to integrity).
inline void expect_same_solution(const ut_solution &a, const ut_solution &b, int mode) {
    EXPECT_EQ(a.status, b.status) << "mode " << mode;
    const size_t n = offsetof(ut_solution, integrity) - offsetof(ut_solution, ecef_m);
    EXPECT_EQ(std::memcmp(&a.ecef_m, &b.ecef_m, n), 0) << "mode " << mode;
}

// The synthetic epoch of tests/solve with its truth and rough fix on a point of one arc, solved
// on both maps by one solver each (so the evidence carried across epochs is compared too).
inline void expect_same_solves(const ut_map *a, const ut_map *b, const std::vector<TestArc> &arcs, size_t epochs) {
    ut_solver *sa = nullptr, *sb = nullptr;
    ASSERT_EQ(ut_solver_create(nullptr, a, &sa), UT_OK);
    ASSERT_EQ(ut_solver_create(nullptr, b, &sb), UT_OK);
    static ut_epoch e;
    static ut_result ra, rb;
    int with_street = 0;
    for (size_t i = 0; i < epochs; ++i) {
        const TestArc &t = arcs[i * 7 % arcs.size()];
        Scene sc;
        sc.lat_deg = 0.7 * t.points[0].lat_deg + 0.3 * t.points[1].lat_deg;
        sc.lon_deg = 0.7 * t.points[0].lon_deg + 0.3 * t.points[1].lon_deg;
        sc.street_azimuth_deg = 35.0 + 10.0 * static_cast<double>(i);
        make_epoch(sc, robust_sky(sc, 8, 3, 1, 2, true), &e);
        e.tow_s += static_cast<double>(i);
        e.use_street_override = 0;
        e.rough_lat_deg = sc.lat_deg + 1e-5;
        e.rough_lon_deg = sc.lon_deg;
        std::memset(&ra, 0, sizeof ra);
        std::memset(&rb, 0, sizeof rb);
        EXPECT_EQ(ut_solve(sa, &e, &ra), ut_solve(sb, &e, &rb)) << "epoch " << i;
        ASSERT_EQ(ra.has_street, rb.has_street);
        with_street += ra.has_street;
        EXPECT_EQ(std::memcmp(&ra.street, &rb.street, sizeof ra.street), 0) << "epoch " << i;
        for (int m = 0; m < UT_NUM_MODES; ++m) expect_same_solution(ra.solutions[m], rb.solutions[m], m);
        ASSERT_EQ(ra.num_satellites, rb.num_satellites);
        for (size_t k = 0; k < ra.num_satellites; ++k) {
            EXPECT_EQ(ra.sats[k].classification.path, rb.sats[k].classification.path);
            EXPECT_EQ(std::memcmp(&ra.sats[k].classification.extra_path_m, &rb.sats[k].classification.extra_path_m,
                                  sizeof(double)),
                      0);
        }
    }
    EXPECT_GT(with_street, static_cast<int>(epochs / 2));
    ut_solver_destroy(sa);
    ut_solver_destroy(sb);
}

}  // namespace ut_test
