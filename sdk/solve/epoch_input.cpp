// The epoch as the solver takes it: the input checks of ut_solve() (their statuses in
// ut.h), and each satellite's corrected range, weight and clock column.
#include "solve/solver_state.hpp"

namespace ut::solver {

ut_status validate_epoch(const ut_solver_config &c, const ut_epoch &e) {
    if (e.num_satellites > UT_MAX_SATELLITES) return UT_ERR_TOO_MANY_SATELLITES;
    if (!finite(e.rough_lat_deg) || !finite(e.rough_lon_deg) || !finite(e.rough_height_m) ||
        !finite(e.tow_s) || std::isinf(e.heading_deg))
        return UT_ERR_NOT_FINITE;
    for (size_t i = 0; i < e.num_satellites; ++i) {
        const ut_satellite_obs &o = e.sats[i];
        if (!finite(o.sat_ecef_m[0]) || !finite(o.sat_ecef_m[1]) || !finite(o.sat_ecef_m[2]) ||
            !finite(o.pseudorange_m) || std::isinf(o.sigma_m) || std::isinf(o.cn0_dbhz))
            return UT_ERR_NOT_FINITE;
        const ut_satellite_motion &m = e.motion[i];
        if ((m.flags & UT_MOTION_RANGE_RATE) &&
            (!finite(m.pseudorange_rate_mps) || !finite(m.sat_velocity_ecef_mps[0]) ||
             !finite(m.sat_velocity_ecef_mps[1]) || !finite(m.sat_velocity_ecef_mps[2])))
            return UT_ERR_NOT_FINITE;
        if ((m.flags & UT_MOTION_CARRIER) && !finite(m.carrier_range_m)) return UT_ERR_NOT_FINITE;
    }
    if (e.use_street_override) {
        const ut_match &m = e.street_override;
        const double v[] = {m.trench.w_left_m,    m.trench.w_right_m, m.trench.h_left_m, m.trench.h_right_m,
                            m.street_azimuth_deg, m.matched_lat_deg,  m.matched_lon_deg};
        for (double x : v)
            if (!finite(x)) return UT_ERR_NOT_FINITE;
    }
    if (e.rough_lat_deg < -90.0 || e.rough_lat_deg > 90.0) return UT_ERR_LATITUDE_OUT_OF_RANGE;
    if (std::fabs(e.rough_height_m) > 1e5) return UT_ERR_POSITION_NOT_NEAR_EARTH;
    if (e.gps_week < 0 || e.tow_s < 0.0 || e.tow_s >= 604800.0) return UT_ERR_TIME_OUT_OF_RANGE;
    for (size_t i = 0; i < e.num_satellites; ++i) {
        const int con = enum_value(e.sats[i].constellation);
        if (con < 0 || con >= UT_NUM_CONSTELLATIONS) return UT_ERR_UNKNOWN_CONSTELLATION;
    }
    for (size_t i = 0; i < e.num_satellites; ++i)
        if (!std::isnan(e.sats[i].sigma_m) && !(e.sats[i].sigma_m > 0.0)) return UT_ERR_SIGMA_NOT_POSITIVE;
    // Weights 1e16 apart already cost the normal matrix most of its digits.
    for (size_t i = 0; i < e.num_satellites; ++i)
        if (!std::isnan(e.sats[i].sigma_m) && (e.sats[i].sigma_m < 1e-3 || e.sats[i].sigma_m > 1e5))
            return UT_ERR_SIGMA_OUT_OF_RANGE;
    for (size_t i = 0; i < e.num_satellites; ++i) {
        const double radius_m =
            Vec3(e.sats[i].sat_ecef_m[0], e.sats[i].sat_ecef_m[1], e.sats[i].sat_ecef_m[2]).norm();
        if (radius_m < 1e7 || radius_m > 5e7) return UT_ERR_SATELLITE_NOT_IN_ORBIT;
    }
    for (size_t i = 0; i < e.num_satellites; ++i)
        for (size_t j = i + 1; j < e.num_satellites; ++j)
            if (e.sats[i].constellation == e.sats[j].constellation && e.sats[i].prn == e.sats[j].prn)
                return UT_ERR_DUPLICATE_SATELLITE;
    for (size_t i = 0; i < e.num_satellites; ++i)
        if (!ut::abi::all_zero(e.sats[i].reserved, sizeof e.sats[i].reserved)) return UT_ERR_STRUCT_VERSION;
    for (size_t i = 0; i < e.num_satellites; ++i) {
        const ut_satellite_motion &m = e.motion[i];
        if ((m.flags & ~UT_MOTION_FLAGS_ALL) != 0 || m.reserved0 != 0 ||
            !ut::abi::all_zero(m.reserved, sizeof m.reserved))
            return UT_ERR_STRUCT_VERSION;
    }
    if (e.use_street_override &&
        !ut::abi::all_zero(e.street_override.reserved, sizeof e.street_override.reserved))
        return UT_ERR_STRUCT_VERSION;
    if (e.use_street_override) {
        const ut_trench &t = e.street_override.trench;
        if (!(t.w_left_m > 0.0) || !(t.w_right_m > 0.0)) return UT_ERR_WIDTH_NOT_POSITIVE;
        if (t.h_left_m < 0.0 || t.h_right_m < 0.0) return UT_ERR_HEIGHT_NEGATIVE;
        if (e.street_override.matched_lat_deg < -90.0 || e.street_override.matched_lat_deg > 90.0)
            return UT_ERR_LATITUDE_OUT_OF_RANGE;
    }
    if (e.num_satellites < 4) return UT_ERR_TOO_FEW_SATELLITES;
    (void)c;
    return UT_OK;
}

static double klobuchar_scale(ut_constellation con) {
    // The broadcast model is for GPS L1; the delay scales with 1/f^2.
    switch (con) {
        case UT_CONSTELLATION_GLONASS:
            return sqr(1575.42 / 1602.0);
        case UT_CONSTELLATION_BEIDOU:
            return sqr(1575.42 / 1561.098);
        default:
            return 1.0;
    }
}

// Mask, weights and atmosphere at the rough fix. Returns the number above the mask.
int prepare_satellites(ut_solver &s, const ut_epoch &e) {
    const ut_solver_config &c = s.cfg;
    const ut::Geodetic rough{e.rough_lat_deg * ut::kRadPerDeg, e.rough_lon_deg * ut::kRadPerDeg,
                             e.rough_height_m};
    const Vec3 rough_ecef = ut::geodetic_to_ecef(rough);
    const double mask_rad = c.elevation_mask_deg * ut::kRadPerDeg;
    const double sin_floor = std::sin(c.min_weight_elevation_deg * ut::kRadPerDeg);
    int above = 0;
    s.num_sats = static_cast<int>(e.num_satellites);
    for (int i = 0; i < s.num_sats; ++i) {
        const ut_satellite_obs &o = e.sats[i];
        SatInput &si = s.sats[i];
        si.sat_ecef = Vec3(o.sat_ecef_m[0], o.sat_ecef_m[1], o.sat_ecef_m[2]);
        si.clock_col = 3 + static_cast<int>(o.constellation);
        const ut::AzEl ae = ut::azimuth_elevation(rough_ecef, rough, si.sat_ecef);
        si.el_rad = ae.elevation_rad;
        si.usable = ae.elevation_rad >= mask_rad && ae.elevation_rad > 0.0;
        if (si.usable) ++above;
        const double sin_el = std::fmax(std::sin(ae.elevation_rad), sin_floor);
        double var = 0.0;
        if (std::isnan(o.sigma_m)) {
            double penalty_db = std::isnan(o.cn0_dbhz) ? 0.0 : c.cn0_ref_dbhz - o.cn0_dbhz;
            penalty_db = penalty_db < 0.0
                             ? 0.0
                             : (penalty_db > c.cn0_max_penalty_db ? c.cn0_max_penalty_db : penalty_db);
            var = sqr(c.sigma0_m / sin_el) * std::pow(10.0, penalty_db / 10.0);
        } else {
            var = sqr(o.sigma_m);
        }
        double range = o.pseudorange_m;
        // Motion: the rate (implausible ones, beyond any satellite's, are not used) and the
        // carrier filter, which runs for every satellite with a carrier; its output replaces
        // the code of a satellite the last epoch judged LOS.
        const ut_satellite_motion &mo = e.motion[i];
        const Vec3 sat_v(mo.sat_velocity_ecef_mps[0], mo.sat_velocity_ecef_mps[1],
                         mo.sat_velocity_ecef_mps[2]);
        si.has_rate = c.velocity_estimation && (mo.flags & UT_MOTION_RANGE_RATE) &&
                      std::fabs(mo.pseudorange_rate_mps) <= 1e5 && sat_v.norm() <= 1e5;
        si.sat_velocity = sat_v;
        si.rate_mps = mo.pseudorange_rate_mps;
        si.rate_sigma_mps = c.range_rate_sigma_mps * std::sqrt(var) / c.sigma0_m;
        si.has_carrier = si.smoothed = false;
        const int con = static_cast<int>(o.constellation);
        const ut::evidence::CarrierMemory *cm = ut::evidence::carrier_of(s.memory, con, o.prn);
        if (s.carrier_settings.enabled && (mo.flags & UT_MOTION_CARRIER) && cm != nullptr) {
            si.has_carrier = true;
            const bool continued = ut::evidence::carrier_step(
                s.carrier_settings, *cm, s.epoch_time_s, o.pseudorange_m, mo.carrier_range_m,
                (mo.flags & UT_MOTION_CARRIER_RESET) != 0, &si.carrier);
            const ut::evidence::SatMemory &sm = s.memory.sats[con][o.prn];
            const double dt = s.epoch_time_s - sm.time_s;
            if (continued && dt > 0.0 && dt <= c.persistence_max_gap_s && sm.prob[kStateLos] >= 0.5) {
                range = si.carrier.smoothed_m;
                si.smoothed = true;
            }
        }
        if (!o.tropo_corrected)
            range -= ut::solve::saastamoinen_delay_m(rough.lat_rad, rough.height_m, ae.elevation_rad);
        if (!o.iono_corrected) {
            if (c.klobuchar_valid) {
                range -=
                    klobuchar_scale(o.constellation) *
                    ut::solve::klobuchar_delay_m(c.klobuchar_alpha, c.klobuchar_beta, rough.lat_rad,
                                                 rough.lon_rad, ae.azimuth_rad, ae.elevation_rad, e.tow_s);
            } else {
                var += sqr(c.iono_sigma_m * ut::solve::iono_obliquity(std::fmax(ae.elevation_rad, 0.0)));
            }
        }
        si.range_m = range;
        si.noise_var = var;
        si.cn0_dbhz = o.cn0_dbhz;
        cn0_likelihood(s, static_cast<int>(o.constellation), &si);
    }
    return above;
}

Vec start_vector(const ut_epoch &e) {
    const ut::Geodetic rough{e.rough_lat_deg * ut::kRadPerDeg, e.rough_lon_deg * ut::kRadPerDeg,
                             e.rough_height_m};
    Vec x = Vec::Zero();
    x.head<3>() = ut::geodetic_to_ecef(rough);
    return x;
}

}  // namespace ut::solver
