#include "predict.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ut::predict {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRadPerDeg = kPi / 180.0;

double sqr(double x) { return x * x; }

double clamp01(double x) { return x < 0.0 ? 0.0 : (x > 1.0 ? 1.0 : x); }

// The solver's iono term when no broadcast Klobuchar set is at hand (atmosphere.cpp's
// obliquity factor, the standard Klobuchar one).
double iono_obliquity(double el_rad) {
    const double t = 0.53 - el_rad / kPi;
    return 1.0 + 16.0 * t * t * t;
}

}  // namespace

Dop solve_dop(const Row *rows, std::size_t count) {
    // The normal matrix of (position, one clock per constellation) is [A B; B^T D] with D
    // diagonal (a row has one clock), so the position block of its inverse is the inverse
    // of the 3x3 Schur complement S = A - B D^-1 B^T: no general factorisation needed.
    Dop d;
    double s_ee = 0.0, s_en = 0.0, s_eu = 0.0, s_nn = 0.0, s_nu = 0.0, s_uu = 0.0;
    double b[UT_NUM_CONSTELLATIONS][3] = {};
    double w_sum[UT_NUM_CONSTELLATIONS] = {};
    bool present[UT_NUM_CONSTELLATIONS] = {};
    for (std::size_t i = 0; i < count; ++i) {
        const Row &r = rows[i];
        const int c = r.constellation;
        if (c < 0 || c >= UT_NUM_CONSTELLATIONS) return d;
        const double w = r.weight;
        s_ee += w * r.e * r.e, s_en += w * r.e * r.n, s_eu += w * r.e * r.u;
        s_nn += w * r.n * r.n, s_nu += w * r.n * r.u, s_uu += w * r.u * r.u;
        // The position columns are minus the line of sight; the sign cancels in B D^-1 B^T.
        b[c][0] += w * r.e, b[c][1] += w * r.n, b[c][2] += w * r.u;
        w_sum[c] += w;
        present[c] = true;
    }
    int unknowns = 3;
    for (int c = 0; c < UT_NUM_CONSTELLATIONS; ++c) {
        if (!present[c]) continue;
        ++unknowns;
        if (!(w_sum[c] > 0.0)) return d;
        const double k = 1.0 / w_sum[c];
        s_ee -= k * b[c][0] * b[c][0], s_en -= k * b[c][0] * b[c][1], s_eu -= k * b[c][0] * b[c][2];
        s_nn -= k * b[c][1] * b[c][1], s_nu -= k * b[c][1] * b[c][2], s_uu -= k * b[c][2] * b[c][2];
    }
    if (static_cast<int>(count) < unknowns) return d;
    // Cofactors of the symmetric S. Singular when a pivot of its LDL^T (s_ee, c_uu / s_ee,
    // det / c_uu) is negligible against the total weight, the scale of the normal matrix's
    // diagonal: the rule of a pivoted factorisation of the whole matrix.
    const double c_ee = s_nn * s_uu - s_nu * s_nu, c_nn = s_ee * s_uu - s_eu * s_eu, c_uu = s_ee * s_nn - s_en * s_en;
    const double c_en = s_eu * s_nu - s_en * s_uu;
    const double det = s_ee * c_ee + s_en * c_en + s_eu * (s_en * s_nu - s_nn * s_eu);
    double w_total = 0.0;
    for (const double w : w_sum) w_total += w;
    const double tiny = 1e-10 * w_total;
    if (!(s_ee > tiny) || !(c_uu > tiny * s_ee) || !(det > tiny * c_uu)) return d;
    d.q_ee = c_ee / det, d.q_nn = c_nn / det, d.q_uu = c_uu / det, d.q_en = c_en / det;
    if (!(d.q_ee > 0.0 && d.q_nn > 0.0 && d.q_uu > 0.0) || !std::isfinite(d.q_ee + d.q_nn + d.q_uu)) return d;
    d.hdop = std::sqrt(d.q_ee + d.q_nn);
    d.vdop = std::sqrt(d.q_uu);
    d.pdop = std::sqrt(d.q_ee + d.q_nn + d.q_uu);
    d.ok = true;
    return d;
}

double horizontal_semi_axis(const Dop &d) {
    return std::sqrt((d.q_ee + d.q_nn) / 2.0 + std::sqrt(sqr((d.q_ee - d.q_nn) / 2.0) + sqr(d.q_en)));
}

double noise_variance_m2(const ut_solver_config &cfg, double el_deg) {
    const double el_rad = el_deg * kRadPerDeg;
    const double sin_el = std::fmax(std::sin(el_rad), std::sin(cfg.min_weight_elevation_deg * kRadPerDeg));
    double var = sqr(cfg.sigma0_m / sin_el);
    if (!cfg.klobuchar_valid) var += sqr(cfg.iono_sigma_m * iono_obliquity(std::fmax(el_rad, 0.0)));
    return var;
}

void prepare_sky(const SkySat *sats, std::size_t count, const PredictConfig &cfg, std::vector<PreparedSat> *out) {
    out->clear();
    for (std::size_t i = 0; i < count; ++i) {
        const SkySat &s = sats[i];
        if (s.el_deg < cfg.solver.elevation_mask_deg || s.el_deg <= 0.0 || s.el_deg > 90.0) continue;
        PreparedSat p;
        p.sat = s;
        const double az = s.az_deg * kRadPerDeg, el = s.el_deg * kRadPerDeg;
        p.sin_az = std::sin(az), p.cos_az = std::cos(az), p.cos_el = std::cos(el);
        p.e = p.cos_el * p.sin_az;
        p.n = p.cos_el * p.cos_az;
        p.u = std::sin(el);
        p.var_noise_m2 = noise_variance_m2(cfg.solver, s.el_deg);
        out->push_back(p);
    }
}

EpochPrediction predict_epoch(const StationStreet &street, const SkySat *sats, std::size_t count,
                              const PredictConfig &cfg) {
    std::vector<PreparedSat> prepared;
    prepare_sky(sats, count, cfg, &prepared);
    return predict_epoch(street, prepared.data(), prepared.size(), cfg);
}

EpochPrediction predict_epoch(const StationStreet &street, const PreparedSat *sats, std::size_t count,
                              const PredictConfig &cfg) {
    const ut_solver_config &sc = cfg.solver;
    EpochPrediction p;
    Row los_rows[UT_MAX_SATELLITES];
    Row all_rows[UT_MAX_SATELLITES];
    Row mix_rows[UT_MAX_SATELLITES];
    std::size_t n_los = 0, n_all = 0;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double street_rad = street.street_azimuth_deg * kRadPerDeg;
    const double sin_street = std::sin(street_rad), cos_street = std::cos(street_rad);
    // Unit normal of the facades, pointing left of the street direction (east, north).
    const double left_e = -cos_street, left_n = sin_street;
    const double f = sc.prior_floor;
    const double lat_var = sqr(sc.lateral_sigma_m);
    for (std::size_t i = 0; i < count && n_all < UT_MAX_SATELLITES; ++i) {
        const PreparedSat &ps = sats[i];
        const SkySat &s = ps.sat;
        ++p.in_view;
        ut_classification c;
        const ut_status st = ut_classify(&street.trench, street.street_azimuth_deg, sc.antenna_height_m,
                                         street.lateral_offset_m, s.az_deg, s.el_deg, &c);
        if (st != UT_OK) {
            if (p.status == 0) p.status = static_cast<int>(st);
            continue;
        }
        const double var_noise = ps.var_noise_m2;
        Row row;
        row.e = ps.e, row.n = ps.n, row.u = ps.u;
        row.constellation = static_cast<int>(s.constellation);
        row.weight = 1.0;
        all_rows[n_all] = row;
        all_rows[n_all].weight = 1.0 / var_noise;
        switch (c.path) {
            case UT_PATH_LOS:
                ++p.los;
                los_rows[n_los++] = row;
                break;
            case UT_PATH_ONE_REFLECTION:
                ++p.one_reflection;
                break;
            case UT_PATH_TWO_REFLECTIONS:
                ++p.two_reflections;
                break;
            case UT_PATH_BLOCKED:
                ++p.blocked;
                break;
        }

        // The probabilistic mode's geometric prior (ramps around el01 and el12, the floor),
        // and the mean and variance of the range correction over the states.
        // sin(az - street) from the sines and cosines of each.
        const double sin_beta = ps.sin_az * cos_street - ps.cos_az * sin_street;
        const double a = std::fabs(sin_beta);
        const bool on_right = sin_beta > 0.0;
        const double h_opp = (on_right ? street.trench.h_left_m : street.trench.h_right_m) - sc.antenna_height_m;
        const double w_opp = (on_right ? street.trench.w_left_m - street.lateral_offset_m
                                       : street.trench.w_right_m + street.lateral_offset_m);
        const double w_total = street.trench.w_left_m + street.trench.w_right_m;
        const double sw_opp = on_right ? street.w_left_spread_m : street.w_right_spread_m;
        const double sw_sat = on_right ? street.w_right_spread_m : street.w_left_spread_m;
        double p0 = 1.0, p1 = 0.0, p2 = 0.0, pb = 0.0;
        if (c.el_los_deg > 0.0) {
            p0 = clamp01((s.el_deg - c.el_los_deg) / sc.ramp_width_los_deg + 0.5);
            const double s12 =
                clamp01((s.el_deg - c.el_one_reflection_deg) / sc.ramp_width_reflection_deg + 0.5);
            if (c.path == UT_PATH_BLOCKED) {
                pb = 1.0 - p0;
            } else {
                p2 = (1.0 - p0) * (1.0 - s12);
                p1 = std::fmax(1.0 - p0 - p2, 0.0);
                if (h_opp <= 0.0) pb = p1 + p2, p1 = p2 = 0.0;
            }
        }
        const double nlos = 1.0 - p0;
        const double p0f = f + (1.0 - 2.0 * f) * p0;
        if (nlos > 0.0) {
            const double k = (1.0 - p0f) / nlos;
            p1 *= k, p2 *= k, pb *= k;
        } else {
            pb = 1.0 - p0f;
        }
        p0 = p0f;
        const double cos_el = ps.cos_el;
        const double d1 = 2.0 * std::fmax(w_opp, 0.0) * cos_el * a;
        const double d2 = 2.0 * w_total * cos_el * a;
        const double kv = sqr(2.0 * cos_el * a);
        const double v1 = kv * (sqr(sw_opp) + lat_var), v2 = kv * (sqr(sw_opp) + sqr(sw_sat));
        const double mb = sc.blocked_extra_path_mean_m, vb = sqr(sc.blocked_extra_path_sigma_m);
        const double mean = p1 * d1 + p2 * d2 + pb * mb;
        const double second = p1 * (v1 + d1 * d1) + p2 * (v2 + d2 * d2) + pb * (vb + mb * mb);
        const double var_corr = std::fmax(second - mean * mean, 0.0);
        // One reflection arrives from the image mirrored in the opposite facade: its line
        // of sight has the across-street component reversed. Two reflections translate the
        // image, which leaves the direction of a far satellite unchanged.
        Row mirrored = row;
        const double across = row.e * left_e + row.n * left_n;
        mirrored.e -= 2.0 * across * left_e;
        mirrored.n -= 2.0 * across * left_n;
        Row mix = row;
        mix.e = (1.0 - p1) * row.e + p1 * mirrored.e;
        mix.n = (1.0 - p1) * row.n + p1 * mirrored.n;
        mix.weight = sc.prob_deweight ? 1.0 / (var_noise + var_corr) : 1.0 / var_noise;
        mix_rows[n_all] = mix;
        ++n_all;
    }
    const Dop los = solve_dop(los_rows, n_los);
    p.hdop = los.ok ? los.hdop : nan;
    p.vdop = los.ok ? los.vdop : nan;
    p.pdop = los.ok ? los.pdop : nan;
    const Dop all = solve_dop(all_rows, n_all);
    p.hpl_m = all.ok ? sc.k_hpl * horizontal_semi_axis(all) : nan;
    const Dop mix = solve_dop(mix_rows, n_all);
    p.utpl_h_m = mix.ok ? sc.k_utpl * horizontal_semi_axis(mix) : nan;
    return p;
}

double quantile(std::vector<double> &values, double q) {
    if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    for (double &v : values)
        if (std::isnan(v)) v = inf;
    const double pos = q * static_cast<double>(values.size() - 1);
    const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
    const std::size_t hi = std::min(lo + 1, values.size() - 1);
    std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(lo), values.end());
    const double v_lo = values[lo];
    if (hi == lo) return v_lo;
    const double v_hi = *std::min_element(values.begin() + static_cast<std::ptrdiff_t>(lo) + 1, values.end());
    const double t = pos - static_cast<double>(lo);
    if (t == 0.0) return v_lo;
    if (std::isinf(v_hi) || std::isinf(v_lo)) return std::isinf(v_lo) ? v_lo : (t > 0.0 ? v_hi : v_lo);
    return v_lo + t * (v_hi - v_lo);
}

}  // namespace ut::predict
