#include "predict.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/Core>

namespace ut::predict {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRadPerDeg = kPi / 180.0;
constexpr int kMaxUnknowns = 3 + UT_NUM_CONSTELLATIONS;

double sqr(double x) { return x * x; }

double clamp01(double x) { return x < 0.0 ? 0.0 : (x > 1.0 ? 1.0 : x); }

// The solver's iono term when no broadcast Klobuchar set is at hand (atmosphere.cpp's
// obliquity factor, the standard Klobuchar one).
double iono_obliquity(double el_rad) {
    const double t = 0.53 - el_rad / kPi;
    return 1.0 + 16.0 * t * t * t;
}

Row los_row(const SkySat &s, double weight) {
    const double az = s.az_deg * kRadPerDeg, el = s.el_deg * kRadPerDeg;
    Row r;
    r.e = std::cos(el) * std::sin(az);
    r.n = std::cos(el) * std::cos(az);
    r.u = std::sin(el);
    r.constellation = static_cast<int>(s.constellation);
    r.weight = weight;
    return r;
}

}  // namespace

Dop solve_dop(const Row *rows, std::size_t count) {
    Dop d;
    int col[UT_NUM_CONSTELLATIONS];
    for (int &c : col) c = -1;
    int unknowns = 3;
    for (std::size_t i = 0; i < count; ++i) {
        const int c = rows[i].constellation;
        if (c < 0 || c >= UT_NUM_CONSTELLATIONS) return d;
        if (col[c] < 0) col[c] = unknowns++;
    }
    if (static_cast<int>(count) < unknowns) return d;
    using Mat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxUnknowns, kMaxUnknowns>;
    Mat n = Mat::Zero(unknowns, unknowns);
    for (std::size_t i = 0; i < count; ++i) {
        const Row &r = rows[i];
        // Range derivative: minus the line of sight for the position, 1 for the clock.
        double g[kMaxUnknowns] = {};
        g[0] = -r.e, g[1] = -r.n, g[2] = -r.u;
        g[col[r.constellation]] = 1.0;
        for (int a = 0; a < unknowns; ++a)
            for (int b = 0; b < unknowns; ++b) n(a, b) += r.weight * g[a] * g[b];
    }
    const Eigen::LDLT<Mat> ldlt(n);
    if (ldlt.info() != Eigen::Success) return d;
    const auto diag = ldlt.vectorD();
    const double largest = diag.cwiseAbs().maxCoeff();
    if (!(largest > 0.0) || diag.minCoeff() <= 1e-10 * largest) return d;
    Mat rhs = Mat::Zero(unknowns, 3);
    rhs(0, 0) = rhs(1, 1) = rhs(2, 2) = 1.0;
    const Mat q = ldlt.solve(rhs);
    d.q_ee = q(0, 0), d.q_nn = q(1, 1), d.q_uu = q(2, 2), d.q_en = q(0, 1);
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

EpochPrediction predict_epoch(const StationStreet &street, const SkySat *sats, std::size_t count,
                              const PredictConfig &cfg) {
    const ut_solver_config &sc = cfg.solver;
    EpochPrediction p;
    Row los_rows[UT_MAX_SATELLITES];
    Row all_rows[UT_MAX_SATELLITES];
    Row mix_rows[UT_MAX_SATELLITES];
    std::size_t n_los = 0, n_all = 0;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double street_rad = street.street_azimuth_deg * kRadPerDeg;
    // Unit normal of the facades, pointing left of the street direction (east, north).
    const double left_e = -std::cos(street_rad), left_n = std::sin(street_rad);
    const double f = sc.prior_floor;
    const double lat_var = sqr(sc.lateral_sigma_m);
    for (std::size_t i = 0; i < count && n_all < UT_MAX_SATELLITES; ++i) {
        const SkySat &s = sats[i];
        if (s.el_deg < sc.elevation_mask_deg || s.el_deg <= 0.0 || s.el_deg > 90.0) continue;
        ++p.in_view;
        ut_classification c;
        const ut_status st = ut_classify(&street.trench, street.street_azimuth_deg, sc.antenna_height_m,
                                         street.lateral_offset_m, s.az_deg, s.el_deg, &c);
        if (st != UT_OK) {
            if (p.status == 0) p.status = static_cast<int>(st);
            continue;
        }
        const double var_noise = noise_variance_m2(sc, s.el_deg);
        const Row row = los_row(s, 1.0);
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
        const double beta = (s.az_deg - street.street_azimuth_deg) * kRadPerDeg;
        const double a = std::fabs(std::sin(beta));
        const bool on_right = std::sin(beta) > 0.0;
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
        const double cos_el = std::cos(s.el_deg * kRadPerDeg);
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
