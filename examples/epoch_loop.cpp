// The same calls from C++ (one epoch of a toy sky over a street 24 m wide, facades 15 m): RAII around the
// solver, the Android-shaped corrections view for a platform GNSS HAL, and per-mode statuses checked one by
// one. The toy ranges carry no reflections, so the trench modes move away from the (exact) standard solution
// by the corrections they apply: that difference is what a real street's ranges would need.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>

#include "urbantrench/ut.h"

namespace {

struct SolverDeleter {
    void operator()(ut_solver *s) const { ut_solver_destroy(s); }
};

constexpr double kPi = 3.14159265358979323846;

void fill_epoch(ut_epoch &e) {
    const double lat_deg = 60.1699, lon_deg = 24.9384, h_m = 20.0;  // a Helsinki street
    const double lat = lat_deg * kPi / 180, lon = lon_deg * kPi / 180;
    const double a = 6378137.0, f = 1 / 298.257223563, e2 = f * (2 - f);
    const double n = a / std::sqrt(1 - e2 * std::sin(lat) * std::sin(lat));
    const double rx[3] = {(n + h_m) * std::cos(lat) * std::cos(lon),
                          (n + h_m) * std::cos(lat) * std::sin(lon), (n * (1 - e2) + h_m) * std::sin(lat)};
    const double az_el[][2] = {{10, 70}, {100, 45}, {190, 60}, {280, 40},
                               {45, 25}, {135, 18}, {225, 30}, {315, 22}};
    ut_epoch_init(&e, sizeof e);
    e.gps_week = 2400;
    e.tow_s = 1000.0;
    e.rough_lat_deg = lat_deg;
    e.rough_lon_deg = lon_deg;
    e.rough_height_m = h_m;
    e.heading_deg = NAN;
    e.num_satellites = 8;
    for (int i = 0; i < 8; ++i) {
        const double az = az_el[i][0] * kPi / 180, el = az_el[i][1] * kPi / 180;
        const double east = std::cos(el) * std::sin(az), north = std::cos(el) * std::cos(az),
                     up = std::sin(el);
        const double u[3] = {
            -std::sin(lon) * east - std::sin(lat) * std::cos(lon) * north +
                std::cos(lat) * std::cos(lon) * up,
            std::cos(lon) * east - std::sin(lat) * std::sin(lon) * north + std::cos(lat) * std::sin(lon) * up,
            std::cos(lat) * north + std::sin(lat) * up};
        ut_satellite_obs &o = e.sats[i];
        o.constellation = UT_CONSTELLATION_GPS;
        o.prn = i + 1;
        // The satellite at transmission, in the Earth-fixed frame of that time (Sagnac).
        const double theta = 7.2921151467e-5 * 20200e3 / 299792458.0;
        const double sx = rx[0] + 20200e3 * u[0], sy = rx[1] + 20200e3 * u[1];
        o.sat_ecef_m[0] = std::cos(theta) * sx - std::sin(theta) * sy;
        o.sat_ecef_m[1] = std::sin(theta) * sx + std::cos(theta) * sy;
        o.sat_ecef_m[2] = rx[2] + 20200e3 * u[2];
        o.pseudorange_m = 20200e3 + 75.0;
        o.sigma_m = NAN;
        o.cn0_dbhz = 42.0;
        o.iono_corrected = o.tropo_corrected = 1;
    }
    e.use_street_override = 1;
    e.street_override.trench = {12.0, 12.0, 15.0, 15.0};
    e.street_override.street_azimuth_deg = 0.0;
    e.street_override.matched_lat_deg = lat_deg;
    e.street_override.matched_lon_deg = lon_deg;
}

}  // namespace

int main() {
    ut_solver *raw = nullptr;
    if (ut_solver_create(nullptr, nullptr, &raw) != UT_OK) return 1;
    const std::unique_ptr<ut_solver, SolverDeleter> solver(raw);
    static ut_epoch epoch;  // large: keep them out of the stack
    static ut_result result;
    static ut_gnss_measurement_corrections corrections;
    fill_epoch(epoch);
    ut_solve(solver.get(), &epoch, &result);
    const char *names[UT_NUM_MODES] = {"standard", "LOS-only", "corrected", "probabilistic"};
    for (int m = 0; m < UT_NUM_MODES; ++m) {
        const ut_solution &s = result.solutions[m];
        if (s.status != UT_OK) {
            std::printf("%-13s no solution: %s\n", names[m], ut_status_str(s.status));
            continue;
        }
        std::printf("%-13s %.7f %.7f %.1f m  used %d  HPL %.1f  UTPL-3D %.1f m\n", names[m], s.lat_deg,
                    s.lon_deg, s.height_m, s.num_used, s.hpl_m, s.utpl_3d_m);
    }
    const ut_status st = ut_result_to_measurement_corrections(&result, UT_MODE_PROBABILISTIC, &corrections);
    if (st != UT_OK) {
        std::fprintf(stderr, "corrections: %s\n", ut_status_str(st));
        return 1;
    }
    std::printf("environment bearing %.1f deg; toa %llu ns of week\n",
                corrections.environment_bearing_degrees,
                static_cast<unsigned long long>(corrections.toa_gps_nanoseconds_of_week));
    for (size_t i = 0; i < corrections.num_satellites; ++i) {
        const ut_gnss_single_sat_correction &c = corrections.sats[i];
        std::printf(
            "  svid %2d  probSatIsLos %.2f  excessPathLength %5.2f +- %4.2f m%s\n", c.svid, c.prob_sat_is_los,
            c.excess_path_length_meters, c.excess_path_length_uncertainty_meters,
            (c.single_sat_correction_flags & UT_GNSS_HAS_REFLECTING_PLANE) ? "  (reflecting plane)" : "");
    }
    return 0;
}
