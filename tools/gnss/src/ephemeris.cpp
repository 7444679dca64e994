#include "ut/gnss/ephemeris.hpp"

#include <cmath>

#include "core/angles.hpp"
#include "core/geodesy.hpp"

namespace ut::gnss {

namespace {

struct OrbitConstants {
    double mu_m3_s2;
    double earth_rotation_rad_s;
};

OrbitConstants constants_for(System s) {
    switch (s) {
        case System::Galileo:
            return {3.986004418e14, 7.2921151467e-5};  // Galileo OS SIS ICD
        case System::Beidou:
            return {3.986004418e14, 7.2921150e-5};  // BDS-SIS-ICD (CGCS2000)
        default:
            return {3.986005e14, 7.2921151467e-5};  // IS-GPS-200 (also QZSS)
    }
}

bool is_beidou_geo(const SatId &sat) {
    return sat.system == System::Beidou && (sat.prn <= 5 || (sat.prn >= 59 && sat.prn <= 63));
}

bool galileo_inav(const KeplerEphemeris &e) {
    return (e.data_sources & (1 | 4 | 512)) != 0;
}

bool healthy(const KeplerEphemeris &e) {
    if (e.sat.system == System::Galileo) {
        // E1-B data validity and signal health (bits 0-2) for I/NAV; E5a (bits 3-5) for F/NAV.
        return galileo_inav(e) || e.data_sources == 0 ? (e.health & 0x7) == 0 : ((e.health >> 3) & 0x7) == 0;
    }
    return e.health == 0;
}

// Position only, at t in the ECEF frame of t; *sin_e receives sin(E) for the relativistic term.
bool kepler_position(const KeplerEphemeris &eph, const GpsTime &t, Eigen::Vector3d *pos, double *sin_e,
                     double *e_anom) {
    const OrbitConstants k = constants_for(eph.sat.system);
    const double a = eph.sqrt_a_sqrt_m * eph.sqrt_a_sqrt_m;
    const double tk = t - eph.toe;
    const double n = std::sqrt(k.mu_m3_s2 / (a * a * a)) + eph.delta_n_rad_s;
    const double m = eph.m0_rad + n * tk;
    double e_k = m;
    bool converged = false;
    for (int i = 0; i < 30; ++i) {
        const double f = e_k - eph.e * std::sin(e_k) - m;
        const double step = f / (1.0 - eph.e * std::cos(e_k));
        e_k -= step;
        if (std::fabs(step) < 1e-14) {
            converged = true;
            break;
        }
    }
    if (!converged || !std::isfinite(e_k)) return false;
    const double sin_ek = std::sin(e_k), cos_ek = std::cos(e_k);
    const double v = std::atan2(std::sqrt(1.0 - eph.e * eph.e) * sin_ek, cos_ek - eph.e);
    const double phi = v + eph.omega_rad;
    const double s2 = std::sin(2.0 * phi), c2 = std::cos(2.0 * phi);
    const double u = phi + eph.cus_rad * s2 + eph.cuc_rad * c2;
    const double r = a * (1.0 - eph.e * cos_ek) + eph.crs_m * s2 + eph.crc_m * c2;
    const double inc = eph.i0_rad + eph.idot_rad_s * tk + eph.cis_rad * s2 + eph.cic_rad * c2;
    const double xp = r * std::cos(u), yp = r * std::sin(u);
    const double we = k.earth_rotation_rad_s;
    if (is_beidou_geo(eph.sat)) {
        // GEO: the elements are inertial-like; rotate by -5 deg about X, then by the Earth's turn.
        const double om = eph.omega0_rad + eph.omega_dot_rad_s * tk - we * eph.toe_sow;
        const double xg = xp * std::cos(om) - yp * std::cos(inc) * std::sin(om);
        const double yg = xp * std::sin(om) + yp * std::cos(inc) * std::cos(om);
        const double zg = yp * std::sin(inc);
        const double f5 = -5.0 * kPi / 180.0;
        const double cf = std::cos(f5), sf = std::sin(f5);
        const double y5 = cf * yg + sf * zg;
        const double z5 = -sf * yg + cf * zg;
        const double th = we * tk;
        (*pos)(0) = std::cos(th) * xg + std::sin(th) * y5;
        (*pos)(1) = -std::sin(th) * xg + std::cos(th) * y5;
        (*pos)(2) = z5;
    } else {
        const double om = eph.omega0_rad + (eph.omega_dot_rad_s - we) * tk - we * eph.toe_sow;
        (*pos)(0) = xp * std::cos(om) - yp * std::cos(inc) * std::sin(om);
        (*pos)(1) = xp * std::sin(om) + yp * std::cos(inc) * std::cos(om);
        (*pos)(2) = yp * std::sin(inc);
    }
    *sin_e = sin_ek;
    *e_anom = e_k;
    return pos->allFinite();
}

double kepler_clock(const KeplerEphemeris &eph, const GpsTime &t) {
    const double dt = t - eph.toc;
    return eph.af0_s + eph.af1_s_s * dt + eph.af2_s_s2 * dt * dt;
}

// PZ-90 constants of the GLONASS ICD.
constexpr double kGloMu = 3.9860044e14;
constexpr double kGloJ2 = 1.0826257e-3;
constexpr double kGloAe = 6378136.0;
constexpr double kGloOmega = 7.292115e-5;

using State6 = Eigen::Matrix<double, 6, 1>;

// Equations of motion in the rotating PZ-90 frame: central term, J2, the centrifugal
// and Coriolis terms, and the broadcast luni-solar acceleration held constant.
State6 glonass_derivative(const State6 &x, const Eigen::Vector3d &acc) {
    const double r2 = x.head<3>().squaredNorm();
    const double r = std::sqrt(r2);
    const double r3 = r2 * r;
    State6 d;
    if (!(r > 1.0)) {
        d.setZero();
        return d;
    }
    const double a = 1.5 * kGloJ2 * kGloMu * kGloAe * kGloAe / (r2 * r3);
    const double b = 5.0 * x(2) * x(2) / r2;
    const double c = -kGloMu / r3 - a * (1.0 - b);
    const double w2 = kGloOmega * kGloOmega;
    d(0) = x(3);
    d(1) = x(4);
    d(2) = x(5);
    d(3) = (c + w2) * x(0) + 2.0 * kGloOmega * x(4) + acc(0);
    d(4) = (c + w2) * x(1) - 2.0 * kGloOmega * x(3) + acc(1);
    d(5) = (c - 2.0 * a) * x(2) + acc(2);
    return d;
}

State6 glonass_integrate(const GlonassEphemeris &eph, double dt_s) {
    State6 x;
    x << eph.pos_m[0], eph.pos_m[1], eph.pos_m[2], eph.vel_m_s[0], eph.vel_m_s[1], eph.vel_m_s[2];
    const Eigen::Vector3d acc(eph.acc_m_s2[0], eph.acc_m_s2[1], eph.acc_m_s2[2]);
    constexpr double kStep_s = 60.0;
    double remaining = dt_s;
    int guard = 0;
    while (std::fabs(remaining) > 1e-9 && guard++ < 100000) {
        const double h = remaining < 0 ? std::max(remaining, -kStep_s) : std::min(remaining, kStep_s);
        const State6 k1 = glonass_derivative(x, acc);
        const State6 k2 = glonass_derivative(x + 0.5 * h * k1, acc);
        const State6 k3 = glonass_derivative(x + 0.5 * h * k2, acc);
        const State6 k4 = glonass_derivative(x + h * k3, acc);
        x += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        remaining -= h;
    }
    return x;
}

}  // namespace

const char *ephemeris_status_str(EphemerisStatus s) {
    switch (s) {
        case EphemerisStatus::Ok:
            return "ok";
        case EphemerisStatus::Unhealthy:
            return "unhealthy";
        case EphemerisStatus::OutsideFitInterval:
            return "outside_fit_interval";
        case EphemerisStatus::NoEphemeris:
            return "no_ephemeris";
        case EphemerisStatus::UnsupportedSystem:
            return "unsupported_system";
        case EphemerisStatus::NotConverged:
            return "not_converged";
    }
    return "unknown";
}

double validity_half_window_s(const KeplerEphemeris &eph) {
    switch (eph.sat.system) {
        case System::Gps:
            return std::max(7200.0, eph.fit_interval_h * 3600.0 / 2.0);
        case System::Galileo:
            return 10800.0;
        case System::Beidou:
            return 21600.0;
        default:
            return 7200.0;
    }
}

EphemerisStatus kepler_state(const KeplerEphemeris &eph, const GpsTime &t, SatState *out) {
    Eigen::Vector3d p;
    double sin_e = 0.0, e_anom = 0.0;
    if (!kepler_position(eph, t, &p, &sin_e, &e_anom)) return EphemerisStatus::NotConverged;
    // Velocity and clock drift by central differences: +-0.5 s keeps both the truncation
    // (orbit jerk ~1e-4 m/s^3) and the rounding error well below 1 mm/s.
    constexpr double h = 0.5;
    Eigen::Vector3d p1, p2;
    double s1 = 0.0, s2 = 0.0, e1 = 0.0, e2 = 0.0;
    if (!kepler_position(eph, t.plus_seconds(-h), &p1, &s1, &e1) ||
        !kepler_position(eph, t.plus_seconds(h), &p2, &s2, &e2))
        return EphemerisStatus::NotConverged;
    const OrbitConstants k = constants_for(eph.sat.system);
    const double f_rel = -2.0 * std::sqrt(k.mu_m3_s2) / (kSpeedOfLight_m_s * kSpeedOfLight_m_s);
    const double rel = f_rel * eph.e * eph.sqrt_a_sqrt_m * sin_e;
    const double rel1 = f_rel * eph.e * eph.sqrt_a_sqrt_m * s1;
    const double rel2 = f_rel * eph.e * eph.sqrt_a_sqrt_m * s2;
    SatState s;
    s.pos_ecef_m = p;
    s.vel_ecef_m_s = (p2 - p1) / (2.0 * h);
    s.relativistic_s = rel;
    s.clock_bias_s = kepler_clock(eph, t) + rel;
    s.clock_drift_s_s =
        (kepler_clock(eph, t.plus_seconds(h)) + rel2 - kepler_clock(eph, t.plus_seconds(-h)) - rel1) /
        (2.0 * h);
    switch (eph.sat.system) {
        case System::Galileo:
            s.group_delay_s =
                galileo_inav(eph) || eph.data_sources == 0 ? eph.group_delay_s[1] : eph.group_delay_s[0];
            break;
        default:
            s.group_delay_s = eph.group_delay_s[0];
            break;
    }
    s.iode = eph.iode;
    s.toe_age_s = t - eph.toe;
    *out = s;
    return EphemerisStatus::Ok;
}

EphemerisStatus glonass_state(const GlonassEphemeris &eph, const GpsTime &t, SatState *out) {
    const double dt = t - eph.toe;
    if (!std::isfinite(dt) || std::fabs(dt) > 86400.0) return EphemerisStatus::OutsideFitInterval;
    const State6 x = glonass_integrate(eph, dt);
    if (!x.allFinite()) return EphemerisStatus::NotConverged;
    SatState s;
    s.pos_ecef_m = x.head<3>();
    s.vel_ecef_m_s = x.tail<3>();
    s.clock_bias_s = eph.clock_bias_s + eph.gamma_n * dt;
    s.clock_drift_s_s = eph.gamma_n;
    s.relativistic_s = 0.0;  // included in the broadcast clock
    s.group_delay_s = 0.0;
    s.glonass_channel = eph.frequency_channel;
    s.toe_age_s = dt;
    *out = s;
    return EphemerisStatus::Ok;
}

void EphemerisStore::add(const NavData &nav) {
    for (const auto &e : nav.kepler) add(e);
    for (const auto &g : nav.glonass) add(g);
    if (!klobuchar_.valid && nav.klobuchar.valid) klobuchar_ = nav.klobuchar;
}

void EphemerisStore::add(const KeplerEphemeris &eph) {
    kepler_[eph.sat].push_back(eph);
}
void EphemerisStore::add(const GlonassEphemeris &eph) {
    glonass_[eph.sat].push_back(eph);
}

std::size_t EphemerisStore::size() const {
    std::size_t n = 0;
    for (const auto &kv : kepler_) n += kv.second.size();
    for (const auto &kv : glonass_) n += kv.second.size();
    return n;
}

std::vector<SatId> EphemerisStore::satellites() const {
    std::vector<SatId> out;
    for (const auto &kv : kepler_) out.push_back(kv.first);
    for (const auto &kv : glonass_) out.push_back(kv.first);
    return out;
}

bool EphemerisStore::glonass_channel(int slot, int *k) const {
    const auto it = glonass_.find(SatId{System::Glonass, slot});
    if (it == glonass_.end() || it->second.empty()) return false;
    if (k) *k = it->second.back().frequency_channel;
    return true;
}

EphemerisStatus EphemerisStore::select(const SatId &sat, const GpsTime &t, const KeplerEphemeris **kepler,
                                       const GlonassEphemeris **glonass) const {
    if (kepler) *kepler = nullptr;
    if (glonass) *glonass = nullptr;
    if (sat.system == System::Sbas || sat.system == System::Irnss) return EphemerisStatus::UnsupportedSystem;
    if (sat.system == System::Glonass) {
        const auto it = glonass_.find(sat);
        if (it == glonass_.end() || it->second.empty()) return EphemerisStatus::NoEphemeris;
        const GlonassEphemeris *best = nullptr;
        bool unhealthy_in_window = false;
        double best_dt = 0.0;
        for (const auto &g : it->second) {
            const double dt = std::fabs(t - g.toe);
            if (dt > kGlonassValidity_s) continue;
            if (g.health != 0) {
                unhealthy_in_window = true;
                continue;
            }
            if (!best || dt <= best_dt) {
                best = &g;
                best_dt = dt;
            }
        }
        if (!best)
            return unhealthy_in_window ? EphemerisStatus::Unhealthy : EphemerisStatus::OutsideFitInterval;
        if (glonass) *glonass = best;
        return EphemerisStatus::Ok;
    }
    const auto it = kepler_.find(sat);
    if (it == kepler_.end() || it->second.empty()) return EphemerisStatus::NoEphemeris;
    bool unhealthy_in_window = false;
    const KeplerEphemeris *best = nullptr;
    for (int pass = 0; pass < 2 && !best; ++pass) {
        double best_dt = 0.0;
        for (const auto &e : it->second) {
            // Galileo: first pass I/NAV only (the E1 clock), second pass anything.
            if (sat.system == System::Galileo && pass == 0 && !galileo_inav(e) && e.data_sources != 0)
                continue;
            const double dt = std::fabs(t - e.toe);
            if (dt > validity_half_window_s(e)) continue;
            if (!healthy(e)) {
                unhealthy_in_window = true;
                continue;
            }
            if (!best || dt <= best_dt) {
                best = &e;
                best_dt = dt;
            }
        }
        if (sat.system != System::Galileo) break;
    }
    if (!best) return unhealthy_in_window ? EphemerisStatus::Unhealthy : EphemerisStatus::OutsideFitInterval;
    if (kepler) *kepler = best;
    return EphemerisStatus::Ok;
}

EphemerisStatus EphemerisStore::satellite_state(const SatId &sat, const GpsTime &t, SatState *out) const {
    const KeplerEphemeris *k = nullptr;
    const GlonassEphemeris *g = nullptr;
    const EphemerisStatus st = select(sat, t, &k, &g);
    if (st != EphemerisStatus::Ok) return st;
    SatState s;
    const EphemerisStatus r = k ? kepler_state(*k, t, &s) : glonass_state(*g, t, &s);
    if (r == EphemerisStatus::Ok && out) *out = s;
    return r;
}

Eigen::Vector3d rotate_to_reception_frame(const Eigen::Vector3d &pos_ecef_m, double flight_time_s) {
    const double th = kEarthRotation_rad_s * flight_time_s;
    const double c = std::cos(th), s = std::sin(th);
    return Eigen::Vector3d(c * pos_ecef_m(0) + s * pos_ecef_m(1), -s * pos_ecef_m(0) + c * pos_ecef_m(1),
                           pos_ecef_m(2));
}

EphemerisStatus state_at_transmission(const EphemerisStore &store, const SatId &sat, const GpsTime &t_rx,
                                      double pseudorange_m, SatState *out, double *flight_time_s) {
    GpsTime t_tx = t_rx.plus_seconds(-pseudorange_m / kSpeedOfLight_m_s);
    SatState s;
    // The ephemeris is chosen once, at the reception time, so that an epoch never mixes records.
    const KeplerEphemeris *k = nullptr;
    const GlonassEphemeris *g = nullptr;
    const EphemerisStatus st = store.select(sat, t_rx, &k, &g);
    if (st != EphemerisStatus::Ok) return st;
    for (int i = 0; i < 2; ++i) {
        const EphemerisStatus r = k ? kepler_state(*k, t_tx, &s) : glonass_state(*g, t_tx, &s);
        if (r != EphemerisStatus::Ok) return r;
        t_tx = t_rx.plus_seconds(-pseudorange_m / kSpeedOfLight_m_s - s.clock_bias_s);
    }
    const EphemerisStatus r = k ? kepler_state(*k, t_tx, &s) : glonass_state(*g, t_tx, &s);
    if (r != EphemerisStatus::Ok) return r;
    if (out) *out = s;
    if (flight_time_s) *flight_time_s = t_rx - t_tx;
    return EphemerisStatus::Ok;
}

double reference_frequency_hz(System system, int glonass_channel) {
    switch (system) {
        case System::Glonass:
            return 1602.0e6 + 0.5625e6 * glonass_channel;
        case System::Beidou:
            return 1561.098e6;
        case System::Irnss:
            return 1176.45e6;
        default:
            return 1575.42e6;
    }
}

}  // namespace ut::gnss
