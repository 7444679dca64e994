// Bare-metal test of ut_map_from_blob_in: the map test's three streets (tests/map/street_scene.hpp,
// lateral offset 0) and the main street's opening onto the cross street, as a UTB blob compiled
// into the program (street_blob.inc: a const array, so in flash; written on the host by
// tests/map/map_blob_firmware_test.cpp, which checks that it is still the scene's), loaded into a
// static arena, the rough fix matched on it and the synthetic epoch solved with it. Checked:
//   - the match is the main street with its widths and heights, the rough fix's lateral offset
//     (3 m) and along-track position (206 m) to 5 cm, and the map's opening is there;
//   - the blob's map answers as the map this target builds itself from the same streets
//     (ut_map_from_arcs_in; to 1e-6 m, since the blob's vertices were computed by the host's libm);
//   - the corrected and LOS-only solutions are the truth to 1 cm, every state the ray-traced one;
//   - nothing allocates from the size query to the solve (malloc, calloc, realloc wrapped);
//   - bad blobs are statuses: truncated, one byte changed, no magic, too small an arena.
// Runs under qemu-arm as a semihosting program; prints "N passed, M failed".
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>

#include "map/street_scene.hpp"
#include "solve/synthetic.hpp"
#include "street_blob.inc"
#include "test_support.hpp"
#include "urbantrench/ut.h"

namespace {

using fw_test::check;

unsigned char g_map_memory[32 * 1024];
unsigned char g_arcs_map_memory[32 * 1024];
unsigned char g_solver_memory[400 * 1024];
unsigned char g_blob_copy[sizeof kStreetBlob];
ut_epoch g_epoch;
ut_result g_result;

double error_m(const ut_solution &s, const Eigen::Vector3d &truth) {
    return (Eigen::Vector3d(s.ecef_m[0], s.ecef_m[1], s.ecef_m[2]) - truth).norm();
}

ut_status load(const unsigned char *blob, size_t size) {
    ut_map *m = nullptr;
    const ut_status s = ut_map_from_blob_in(blob, size, g_arcs_map_memory, sizeof g_arcs_map_memory, &m);
    ut_map_close(m);
    return s;
}

}  // namespace

int main() {
    ut_test::Scene sc;
    static ut_test::StreetScene scene;
    ut_test::make_street_scene(sc, &scene);
    const double az = sc.street_azimuth_deg * ut_test::kDeg;
    const double left_e = -std::cos(az), left_n = std::sin(az);
    const ut_test::SynthTruth t = ut_test::make_epoch(sc, ut_test::robust_sky(sc, 7, 3, 2, 2, true), &g_epoch);
    // The rough fix 6 m ahead of the truth and 3 m to its left, matched by the solver on the map.
    const Eigen::Vector3d rough_ecef =
        ut_test::llh_to_ecef(sc.lat_deg, sc.lon_deg, 0.0) +
        ut_test::enu_basis(sc.lat_deg, sc.lon_deg).transpose() *
            Eigen::Vector3d(6.0 * std::sin(az) + 3.0 * left_e, 6.0 * std::cos(az) + 3.0 * left_n, 0.0);
    ut_test::ecef_to_latlon(rough_ecef, &g_epoch.rough_lat_deg, &g_epoch.rough_lon_deg);
    g_epoch.use_street_override = 0;

    fw_test::allocations = 0;
    fw_test::counting = true;
    std::size_t need = 0;
    const ut_status size_status = ut_map_from_blob_memory_size(kStreetBlob, sizeof kStreetBlob, &need);
    ut_map *map = nullptr;
    const ut_status map_status = ut_map_from_blob_in(kStreetBlob, sizeof kStreetBlob, g_map_memory, sizeof g_map_memory, &map);
    ut_match m{};
    const ut_status match_status =
        map != nullptr ? ut_map_match(map, g_epoch.rough_lat_deg, g_epoch.rough_lon_deg, NAN, 30.0, &m) : UT_ERR_NO_MAP;
    ut_opening openings[UT_MAX_OPENINGS_PER_ARC];
    std::size_t num_openings = 99, num_parallel = 99;
    const ut_status openings_status =
        map != nullptr ? ut_map_openings(map, ut_test::StreetScene::kOpeningArc, openings, UT_MAX_OPENINGS_PER_ARC,
                                         &num_openings)
                       : UT_ERR_NO_MAP;
    if (map != nullptr) ut_map_openings(map, 7, nullptr, 0, &num_parallel);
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
    std::printf("blob of %lu bytes; map of 3 arcs: %lu bytes of the arena; %ld allocation(s) from the size query "
                "to the solve\n",
                static_cast<unsigned long>(sizeof kStreetBlob), static_cast<unsigned long>(need), fw_test::allocations);
    check(size_status == UT_OK && map_status == UT_OK && need <= sizeof g_map_memory, "map built from the blob in the arena",
          static_cast<double>(need));
    check(fw_test::allocations == 0, "nothing allocates", static_cast<double>(fw_test::allocations));

    check(match_status == UT_OK && m.arc_id == 3, "the rough fix matches the main street", static_cast<double>(m.arc_id));
    check(m.trench.w_left_m == sc.walls.w_left_m && m.trench.w_right_m == sc.walls.w_right_m &&
              m.trench.h_left_m == sc.walls.h_left_m && m.trench.h_right_m == sc.walls.h_right_m,
          "its widths and heights");
    check(std::fabs(std::remainder(m.street_azimuth_deg - sc.street_azimuth_deg, 360.0)) < 0.01,
          "its azimuth to 0.01 deg", m.street_azimuth_deg);
    check(std::fabs(m.lateral_offset_m - 3.0) < 0.05, "lateral offset to 5 cm", m.lateral_offset_m);
    check(std::fabs(m.along_track_m - 206.0) < 0.05, "along-track to 5 cm", m.along_track_m);
    check(openings_status == UT_OK && num_openings == 1 && openings[0].side == ut_test::StreetScene::kOpeningSide &&
              openings[0].start_m == ut_test::StreetScene::kOpeningStart_m &&
              openings[0].end_m == ut_test::StreetScene::kOpeningEnd_m,
          "the main street's opening onto the cross street", static_cast<double>(num_openings));
    check(num_parallel == 0, "the parallel street has none", static_cast<double>(num_parallel));

    // The same streets handed over as arcs, on this target: the same answer.
    ut_map *arcs_map = nullptr;
    ut_match a{};
    const ut_status arcs_status =
        ut_map_from_arcs_in(scene.arcs, 3, g_arcs_map_memory, sizeof g_arcs_map_memory, &arcs_map);
    if (arcs_status == UT_OK) ut_map_match(arcs_map, g_epoch.rough_lat_deg, g_epoch.rough_lon_deg, NAN, 30.0, &a);
    ut_map_close(arcs_map);
    check(arcs_status == UT_OK && a.arc_id == m.arc_id && std::fabs(a.lateral_offset_m - m.lateral_offset_m) < 1e-6 &&
              std::fabs(a.along_track_m - m.along_track_m) < 1e-6 &&
              std::fabs(a.street_azimuth_deg - m.street_azimuth_deg) < 1e-9,
          "as the map of the same arcs built here", a.lateral_offset_m - m.lateral_offset_m);

    check(solver_status == UT_OK && solve_status == UT_OK, "ut_solve with the blob's map UT_OK", solve_status);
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
                error_m(corr, t.ecef), error_m(los, t.ecef), m.lateral_offset_m, m.along_track_m, m.street_azimuth_deg);

    // Bad blobs: a status, no crash.
    check(load(kStreetBlob, sizeof kStreetBlob - 1) == UT_ERR_MAP_TRUNCATED, "one byte short: UT_ERR_MAP_TRUNCATED");
    check(load(kStreetBlob, 40) == UT_ERR_MAP_TRUNCATED, "the first 40 bytes: UT_ERR_MAP_TRUNCATED");
    std::memcpy(g_blob_copy, kStreetBlob, sizeof kStreetBlob);
    g_blob_copy[sizeof kStreetBlob - 3] ^= 0x04;
    check(load(g_blob_copy, sizeof g_blob_copy) == UT_ERR_MAP_CHECKSUM, "a vertex byte changed: UT_ERR_MAP_CHECKSUM");
    std::memcpy(g_blob_copy, kStreetBlob, sizeof kStreetBlob);
    g_blob_copy[1] = 'u';
    check(load(g_blob_copy, sizeof g_blob_copy) == UT_ERR_MAP_NOT_BLOB, "no magic: UT_ERR_MAP_NOT_BLOB");
    ut_map *small = nullptr;
    check(ut_map_from_blob_in(kStreetBlob, sizeof kStreetBlob, g_arcs_map_memory, need - 1, &small) ==
                  UT_ERR_MEMORY_TOO_SMALL &&
              small == nullptr,
          "one byte short of the size query: UT_ERR_MEMORY_TOO_SMALL");
    ut_map_close(map);
    return fw_test::finish();
}
