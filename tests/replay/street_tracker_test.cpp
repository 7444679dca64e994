// The street tracker on a two-street map: the measurements are generated (wall ray trace)
// in street A, the rough fix is pulled towards the parallel street B so that B is the
// nearest arc. The tracker must choose A, the arc that explains the measurements, and its
// solution must beat the one on the nearest arc.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "map/map_test_util.hpp"
#include "solve/solver_fixture.hpp"
#include "solve/synthetic.hpp"
#include "street_tracker.hpp"
#include "urbantrench/ut.h"

namespace {

struct MapCloser {
    void operator()(ut_map *m) const { ut_map_close(m); }
};
using ut_test::SolverDeleter;

// A straight arc through the point `across_m` to the right of (lat, lon), along azimuth.
ut_test::TestArc straight_arc(int64_t id, double lat, double lon, double az_deg, double across_m) {
    const double a = az_deg * ut_test::kDeg;
    const double right_e = std::cos(a), right_n = -std::sin(a);  // right of the axis
    ut_test::TestArc arc;
    arc.arc_id = id;
    for (double along : {-150.0, 150.0}) {
        const double e = along * std::sin(a) + across_m * right_e;
        const double n = along * std::cos(a) + across_m * right_n;
        arc.points.push_back({lon + ut_test::east_deg(lat, e), lat + ut_test::north_deg(lat, n)});
    }
    arc.w_left_spread_m = arc.w_right_spread_m = arc.h_left_spread_m = arc.h_right_spread_m = 0.0;
    return arc;
}

TEST(StreetTracker, ChoosesTheArcThatExplainsTheMeasurements) {
    ut_test::Scene sc;  // street A: 8/10 m to 22/18 m high facades, antenna on its axis
    const std::vector<ut_test::SynthSat> sky = ut_test::robust_sky(sc, 6, 3, 2, 2, false);
    ut_epoch e;
    const ut_test::SynthTruth truth = ut_test::make_epoch(sc, sky, &e);
    e.use_street_override = 0;
    // The wall ray trace gives paths, not signal strengths: no C/N0 evidence.
    for (size_t i = 0; i < e.num_satellites; ++i) e.sats[i].cn0_dbhz = NAN;
    // Street B: 30 m to the right, wide and low (it predicts every satellite LOS).
    ut_test::TestArc a = straight_arc(1, sc.lat_deg, sc.lon_deg, sc.street_azimuth_deg, 0.0);
    a.w_left_m = sc.walls.w_left_m, a.w_right_m = sc.walls.w_right_m;
    a.h_left_m = sc.walls.h_left_m, a.h_right_m = sc.walls.h_right_m;
    ut_test::TestArc b = straight_arc(2, sc.lat_deg, sc.lon_deg, sc.street_azimuth_deg, 30.0);
    b.w_left_m = b.w_right_m = 14.0;
    b.h_left_m = b.h_right_m = 4.0;
    ut_test::TempDir dir;
    const std::string path = dir.file("two_streets.gpkg");
    ASSERT_EQ(ut_test::write_test_map(path, {a, b}), "");
    ut_map *raw_map = nullptr;
    ASSERT_EQ(ut_map_open(path.c_str(), &raw_map), UT_OK);
    std::unique_ptr<ut_map, MapCloser> map(raw_map);
    // Rough fix 18 m to the right of the truth: 12 m from B, 18 m from A.
    const double az = sc.street_azimuth_deg * ut_test::kDeg;
    e.rough_lat_deg = sc.lat_deg + ut_test::north_deg(sc.lat_deg, -18.0 * std::sin(az));
    e.rough_lon_deg = sc.lon_deg + ut_test::east_deg(sc.lat_deg, 18.0 * std::cos(az));
    e.rough_height_m = sc.height_m;
    ut_match nearest;
    ASSERT_EQ(ut_map_match(map.get(), e.rough_lat_deg, e.rough_lon_deg, NAN, 50.0, &nearest), UT_OK);
    ASSERT_EQ(nearest.arc_id, 2);  // the test's premise: matching alone picks the wrong street

    ut_solver_config c = ut_solver_config_default();
    c.match_radius_m = 50.0;
    ut_solver *raw_solver = nullptr;
    ASSERT_EQ(ut_solver_create(&c, map.get(), &raw_solver), UT_OK);
    std::unique_ptr<ut_solver, SolverDeleter> solver(raw_solver);
    auto result = std::make_unique<ut_result>();
    ut_solve(solver.get(), &e, result.get());
    const ut_solution &on_nearest = result->solutions[UT_MODE_PROBABILISTIC];
    ASSERT_EQ(on_nearest.status, UT_OK);
    ASSERT_EQ(result->street.arc_id, 2);
    const double err_nearest = ut_test::error_m(on_nearest, truth.ecef);

    ut::replay::StreetTracker tracker;
    for (int epoch = 0; epoch < 5; ++epoch) {
        ut_solve(solver.get(), &e, result.get());  // scratch use of the result between epochs
        ASSERT_EQ(tracker.solve(map.get(), solver.get(), UT_MODE_PROBABILISTIC, &e, result.get()), UT_OK);
        EXPECT_EQ(result->street.arc_id, 1) << "epoch " << epoch;
        EXPECT_EQ(e.use_street_override, 0);
    }
    EXPECT_EQ(tracker.current_arc(), 1);
    EXPECT_EQ(tracker.switches(), 0);
    const ut_solution &tracked = result->solutions[UT_MODE_PROBABILISTIC];
    const double err_tracked = ut_test::error_m(tracked, truth.ecef);
    std::printf("error on the nearest arc %.2f m, on the tracked one %.2f m\n", err_nearest, err_tracked);
    EXPECT_LT(err_tracked, 0.25 * err_nearest);
}

}  // namespace
