// Bare-metal test of the map part of the core: a hand-built scene of three streets given as
// arcs (tests/map/street_scene.hpp: the synthetic street of tests/solve, 8 / 10 m to the
// facades, 22 / 18 m high, at azimuth 35 deg through the truth; a parallel street 90 m to its
// left; a cross street)
// becomes a map in a static arena (ut_map_from_arcs_in), a rough fix is matched on it and
// the synthetic epoch is solved with the map instead of the street override. Checked against
// the scene's own answers, computed here in the street's plane (not by the SDK):
//   - the match is the main street, with its widths and heights, its azimuth to 0.01 deg,
//     the rough fix's signed lateral offset and its along-track position to 5 cm;
//   - the corrected and LOS-only solutions with the map are the truth to 1 cm, and every
//     satellite's trench state is the ray-traced one;
//   - nothing allocates (malloc, calloc, realloc wrapped and counted from the size query to
//     the last solve; no operator new is defined, so libstdc++'s would be counted too);
//   - bad input is a status: too small an arena, a corrupt arc.
// Runs under qemu-arm as a semihosting program; prints "N passed, M failed" and exits 0 only
// when all passed.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "map/street_scene.hpp"
#include "solve/synthetic.hpp"
#include "test_support.hpp"
#include "urbantrench/ut.h"

namespace {

using fw_test::check;

unsigned char g_map_memory[32 * 1024];
unsigned char g_solver_memory[400 * 1024];
ut_epoch g_epoch;
ut_result g_result;

double error_m(const ut_solution &s, const Eigen::Vector3d &truth) {
    return (Eigen::Vector3d(s.ecef_m[0], s.ecef_m[1], s.ecef_m[2]) - truth).norm();
}

}  // namespace

int main() {
    static ut_test::StreetScene scene;
    for (double offset : {0.0, 2.5, -3.0}) {
        ut_test::Scene sc;
        sc.lateral_offset_m = offset;
        const double az = sc.street_azimuth_deg * ut_test::kDeg;
        const double left_e = -std::cos(az), left_n = std::sin(az);
        ut_test::make_street_scene(sc, &scene);
        const ut_arc *arcs = scene.arcs;
        std::printf("-- lateral offset %.1f m\n", offset);

        const ut_test::SynthTruth t =
            ut_test::make_epoch(sc, ut_test::robust_sky(sc, 7, 3, 2, 2, true), &g_epoch);
        // A rough fix 6 m ahead of the truth and 3 m to its left, matched by the solver on the map.
        const double rough_e = 6.0 * std::sin(az) + 3.0 * left_e, rough_n = 6.0 * std::cos(az) + 3.0 * left_n;
        const Eigen::Vector3d rough_ecef = ut_test::llh_to_ecef(sc.lat_deg, sc.lon_deg, 0.0) +
                                           ut_test::enu_basis(sc.lat_deg, sc.lon_deg).transpose() *
                                               Eigen::Vector3d(rough_e, rough_n, 0.0);
        ut_test::ecef_to_latlon(rough_ecef, &g_epoch.rough_lat_deg, &g_epoch.rough_lon_deg);
        g_epoch.use_street_override = 0;

        fw_test::allocations = 0;
        fw_test::counting = true;
        std::size_t need = 0;
        const ut_status size_status = ut_map_from_arcs_memory_size(arcs, 3, &need);
        ut_map *map = nullptr;
        const ut_status map_status = ut_map_from_arcs_in(arcs, 3, g_map_memory, sizeof g_map_memory, &map);
        ut_match m{};
        const ut_status match_status =
            map != nullptr ? ut_map_match(map, g_epoch.rough_lat_deg, g_epoch.rough_lon_deg, NAN, 30.0, &m)
                           : UT_ERR_NO_MAP;
        ut_solver_config c = ut_solver_config_default();
        c.antenna_height_m = sc.antenna_height_m;
        c.modes = UT_MODE_BIT(UT_MODE_STANDARD) | UT_MODE_BIT(UT_MODE_LOS_ONLY) | UT_MODE_BIT(UT_MODE_CORRECTED);
        c.state_decision = UT_DECISION_GEOMETRY;
        c.integrity_monitoring = 0;
        c.cn0_reference_learned = 0;
        ut_solver *s = nullptr;
        const ut_status solver_status = ut_solver_create_in(&c, map, g_solver_memory, sizeof g_solver_memory, &s);
        const ut_status solve_status = s != nullptr ? ut_solve(s, &g_epoch, &g_result) : UT_ERR_NO_MAP;
        ut_solver_destroy(s);
        fw_test::counting = false;
        std::printf("map of 3 arcs: %lu bytes of the arena; %ld allocation(s) from the size query to the solve\n",
                    static_cast<unsigned long>(need), fw_test::allocations);
        check(size_status == UT_OK && map_status == UT_OK && need <= sizeof g_map_memory, "map built in the arena",
              static_cast<double>(need));
        check(fw_test::allocations == 0, "nothing allocates", static_cast<double>(fw_test::allocations));

        // The scene's answer: the main street; in its plane the rough fix is 6 m along from
        // the truth's foot (s = 0 at the arc's middle vertex, 200 m from its first) and
        // 3 m + offset to the left of the axis.
        check(match_status == UT_OK && m.arc_id == 3, "the rough fix matches the main street", static_cast<double>(m.arc_id));
        check(m.trench.w_left_m == sc.walls.w_left_m && m.trench.w_right_m == sc.walls.w_right_m &&
                  m.trench.h_left_m == sc.walls.h_left_m && m.trench.h_right_m == sc.walls.h_right_m,
              "its widths and heights");
        check(std::fabs(std::remainder(m.street_azimuth_deg - sc.street_azimuth_deg, 360.0)) < 0.01,
              "its azimuth to 0.01 deg", m.street_azimuth_deg);
        check(std::fabs(m.lateral_offset_m - (3.0 + offset)) < 0.05, "lateral offset to 5 cm", m.lateral_offset_m);
        check(std::fabs(m.along_track_m - 206.0) < 0.05, "along-track to 5 cm", m.along_track_m);

        check(solver_status == UT_OK && solve_status == UT_OK, "ut_solve with the map UT_OK", solve_status);
        const ut_solution &corr = g_result.solutions[UT_MODE_CORRECTED];
        check(corr.status == UT_OK && error_m(corr, t.ecef) < 0.01, "corrected with the map = truth within 1 cm",
              error_m(corr, t.ecef));
        const ut_solution &los = g_result.solutions[UT_MODE_LOS_ONLY];
        check(los.status == UT_OK && error_m(los, t.ecef) < 0.01, "LOS-only with the map = truth within 1 cm",
              error_m(los, t.ecef));
        int states_ok = 0;
        for (std::size_t i = 0; i < t.state.size(); ++i)
            states_ok += static_cast<int>(g_result.sats[i].classification.path) == t.state[i];
        check(states_ok == static_cast<int>(t.state.size()), "every trench state is the ray-traced one", states_ok);
        std::printf("   corrected error %.5f m, LOS-only %.5f m, match lateral %.4f m along %.4f m azimuth %.6f deg\n",
                    error_m(corr, t.ecef), error_m(los, t.ecef), m.lateral_offset_m, m.along_track_m,
                    m.street_azimuth_deg);

        // Bad input: a status, no crash.
        ut_map *small = nullptr;
        check(ut_map_from_arcs_in(arcs, 3, g_map_memory, need - 1, &small) == UT_ERR_MEMORY_TOO_SMALL && small == nullptr,
              "one byte short of the size query: UT_ERR_MEMORY_TOO_SMALL");
        ut_arc bad[3] = {arcs[0], arcs[1], arcs[2]};
        bad[1].trench.h_left_m = NAN;
        check(ut_map_from_arcs_in(bad, 3, g_map_memory, sizeof g_map_memory, &small) == UT_ERR_MAP_CORRUPT,
              "a NaN height: UT_ERR_MAP_CORRUPT");
        ut_map_close(map);  // frees nothing: the arena is reused by the next scene
    }
    return fw_test::finish();
}
