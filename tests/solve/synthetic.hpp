// Noise-free synthetic epochs for the solver tests, built from a known position and a
// known trench. Geometry from first principles (WGS84 formulas written out here), exact
// Earth rotation during the flight, extra paths from the independent wall ray trace.
#pragma once

#include <cmath>
#include <cstring>
#include <vector>

#include <Eigen/Dense>

#include "common/wall_raytrace.hpp"
#include "urbantrench/ut.h"

namespace ut_test {

inline constexpr double kPiT = 3.14159265358979323846;
inline constexpr double kDeg = kPiT / 180.0;
inline constexpr double kOmegaE = 7.2921151467e-5;
inline constexpr double kC = 299792458.0;

inline Eigen::Vector3d llh_to_ecef(double lat_deg, double lon_deg, double h_m) {
    const double a = 6378137.0, f = 1.0 / 298.257223563, e2 = f * (2 - f);
    const double sl = std::sin(lat_deg * kDeg), cl = std::cos(lat_deg * kDeg);
    const double n = a / std::sqrt(1 - e2 * sl * sl);
    return {(n + h_m) * cl * std::cos(lon_deg * kDeg), (n + h_m) * cl * std::sin(lon_deg * kDeg),
            (n * (1 - e2) + h_m) * sl};
}

// Rows east, north, up.
inline Eigen::Matrix3d enu_basis(double lat_deg, double lon_deg) {
    const double sl = std::sin(lat_deg * kDeg), cl = std::cos(lat_deg * kDeg);
    const double so = std::sin(lon_deg * kDeg), co = std::cos(lon_deg * kDeg);
    Eigen::Matrix3d r;
    r << -so, co, 0, -sl * co, -sl * so, cl, cl * co, cl * so, sl;
    return r;
}

// Geodetic latitude/longitude of an ECEF point (Bowring + iterations; test-only).
inline void ecef_to_latlon(const Eigen::Vector3d &p, double *lat_deg, double *lon_deg) {
    const double a = 6378137.0, f = 1.0 / 298.257223563, e2 = f * (2 - f);
    const double rho = std::hypot(p.x(), p.y());
    double lat = std::atan2(p.z(), rho * (1 - e2));
    for (int i = 0; i < 10; ++i) {
        const double n = a / std::sqrt(1 - e2 * std::sin(lat) * std::sin(lat));
        const double h = rho / std::cos(lat) - n;
        lat = std::atan2(p.z(), rho * (1 - e2 * n / (n + h)));
    }
    *lat_deg = lat / kDeg;
    *lon_deg = std::atan2(p.y(), p.x()) / kDeg;
}

struct SynthSat {
    ut_constellation constellation;
    int prn;
    double az_deg, el_deg;
};

struct Scene {
    double lat_deg = 47.2184, lon_deg = -1.5536, height_m = 52.0;  // truth
    double street_azimuth_deg = 35.0;
    Walls walls{8.0, 10.0, 22.0, 18.0};
    double lateral_offset_m = 0.0;  // truth, positive to the left
    double antenna_height_m = 1.5;
    double clock_m[UT_NUM_CONSTELLATIONS] = {1234.5, -321.0, 87.25, 42.0, 0.0};
    double sigma_scale_m = 1.0;  // sigma_m = scale / sin(el) written into the epoch
    // C/N0 written into the epoch: a LOS profile falling towards the horizon,
    // zenith - rolloff (1 - sin el)^2, less loss_per_bounce per reflection of the ray-traced
    // state (BLOCKED: one), as NLOS signals arrive in real streets.
    double cn0_los_zenith_dbhz = 47.0;
    double cn0_los_rolloff_db = 13.0;
    double cn0_loss_per_bounce_db = 10.0;
};

struct SynthTruth {
    Eigen::Vector3d ecef;
    std::vector<int> state;          // ray-traced state per satellite
    std::vector<double> extra_m;     // ray-traced extra path (NaN blocked)
    std::vector<Eigen::Vector3d> u;  // unit vectors to the satellites (ECEF)
    std::vector<double> sigma_m;
};

inline Eigen::Vector3d street_left_normal_enu(double street_azimuth_deg) {
    const double a = street_azimuth_deg * kDeg;
    return {-std::cos(a), std::sin(a), 0.0};
}

// Fills the epoch; blocked satellites get blocked_error_m on their range (any positive
// value: the trench modes must not use them).
inline SynthTruth make_epoch(const Scene &sc, const std::vector<SynthSat> &sats, ut_epoch *e,
                             double blocked_error_m = 37.0) {
    ut_epoch_init(e, sizeof *e);
    SynthTruth t;
    t.ecef = llh_to_ecef(sc.lat_deg, sc.lon_deg, sc.height_m);
    const Eigen::Matrix3d enu = enu_basis(sc.lat_deg, sc.lon_deg);
    e->gps_week = 2100;
    e->tow_s = 345600.0;
    e->rough_lat_deg = sc.lat_deg + 20.0 / 111000.0;
    e->rough_lon_deg = sc.lon_deg - 25.0 / 75000.0;
    e->rough_height_m = sc.height_m + 8.0;
    e->heading_deg = NAN;
    e->num_satellites = sats.size();
    for (size_t i = 0; i < sats.size(); ++i) {
        const double az = sats[i].az_deg * kDeg, el = sats[i].el_deg * kDeg;
        const Eigen::Vector3d u_enu(std::cos(el) * std::sin(az), std::cos(el) * std::cos(az), std::sin(el));
        const Eigen::Vector3d u = enu.transpose() * u_enu;
        // Distance along u that puts the satellite 26,560 km from the centre.
        const double b = t.ecef.dot(u), c = t.ecef.squaredNorm() - 26560e3 * 26560e3;
        const double dist = -b + std::sqrt(b * b - c);
        const Eigen::Vector3d sat_rx = t.ecef + dist * u;  // in the frame of the reception time
        // Transmission position in the frame of the transmission time: turn back by the
        // Earth's rotation over the flight (iterated: the flight time depends on it).
        const double th = kOmegaE * dist / kC;
        const Eigen::Vector3d sat_tx(std::cos(th) * sat_rx.x() - std::sin(th) * sat_rx.y(),
                                     std::sin(th) * sat_rx.x() + std::cos(th) * sat_rx.y(), sat_rx.z());
        const TracedState ts = trace_state(sc.walls, sc.street_azimuth_deg * kDeg, sc.antenna_height_m,
                                           sc.lateral_offset_m, az, el);
        ut_satellite_obs &o = e->sats[i];
        o.constellation = sats[i].constellation;
        o.prn = sats[i].prn;
        o.sat_ecef_m[0] = sat_tx.x();
        o.sat_ecef_m[1] = sat_tx.y();
        o.sat_ecef_m[2] = sat_tx.z();
        const double extra = ts.state == 3 ? blocked_error_m : ts.extra_path_m;
        o.pseudorange_m = dist + sc.clock_m[sats[i].constellation] + extra;
        o.sigma_m = sc.sigma_scale_m / std::sin(el);
        const int bounces = ts.state == 3 ? 1 : ts.state;
        const double fall = 1.0 - std::sin(el);
        o.cn0_dbhz = sc.cn0_los_zenith_dbhz - sc.cn0_los_rolloff_db * fall * fall -
                     bounces * sc.cn0_loss_per_bounce_db;
        o.iono_corrected = 1;
        o.tropo_corrected = 1;
        t.state.push_back(ts.state);
        t.extra_m.push_back(ts.state == 3 ? NAN : ts.extra_path_m);
        t.u.push_back(u);
        t.sigma_m.push_back(o.sigma_m);
    }
    // The street axis passes lateral_offset_m to the right of the antenna.
    const Eigen::Vector3d ref =
        t.ecef - enu.transpose() * (sc.lateral_offset_m * street_left_normal_enu(sc.street_azimuth_deg));
    e->use_street_override = 1;
    ut_match &m = e->street_override;
    m.trench = {sc.walls.w_left_m, sc.walls.w_right_m, sc.walls.h_left_m, sc.walls.h_right_m};
    m.street_azimuth_deg = sc.street_azimuth_deg;
    ecef_to_latlon(ref, &m.matched_lat_deg, &m.matched_lon_deg);
    m.heading_difference_deg = NAN;
    return t;
}

// Satellites whose ray-traced state is stable under +-1.5 deg of elevation and +-1 m of
// lateral offset, so no test depends on a boundary. States wanted: count per state 0..3.
inline std::vector<SynthSat> robust_sky(const Scene &sc, int want_los, int want_one, int want_two,
                                        int want_blocked, bool two_constellations) {
    std::vector<SynthSat> out;
    int have[4] = {0, 0, 0, 0};
    const int want[4] = {want_los, want_one, want_two, want_blocked};
    int prn = 1;
    for (double el = 8.0; el <= 85.0; el += 7.3) {
        for (double az = 3.0; az < 360.0; az += 23.7) {
            const double az_s = std::fmod(az + 11.0 * el, 360.0);
            int state = -1;
            bool stable = true;
            for (double de : {-1.5, 0.0, 1.5})
                for (double dl : {-1.0, 0.0, 1.0}) {
                    const int s = trace_state(sc.walls, sc.street_azimuth_deg * kDeg, sc.antenna_height_m,
                                              sc.lateral_offset_m + dl, az_s * kDeg, (el + de) * kDeg)
                                      .state;
                    if (state < 0) state = s;
                    stable = stable && s == state;
                }
            if (!stable || have[state] >= want[state]) continue;
            // Spread the sky: no two satellites within 10 deg of each other.
            bool close = false;
            for (const SynthSat &o : out)
                close = close || (std::fabs(o.el_deg - el) < 10.0 &&
                                  std::fabs(std::remainder(o.az_deg - az_s, 360.0)) < 10.0);
            if (close) continue;
            ++have[state];
            const ut_constellation con =
                two_constellations && (out.size() % 3 == 2) ? UT_CONSTELLATION_GALILEO : UT_CONSTELLATION_GPS;
            out.push_back({con, prn++, az_s, el});
        }
    }
    return out;
}

}  // namespace ut_test
