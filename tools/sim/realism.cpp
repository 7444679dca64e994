#include "realism.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "core/geodesy.hpp"
#include "ut/gnss/corrections.hpp"

namespace ut::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kL1Hz = 1575.42e6;

std::vector<std::string> split_csv(const std::string &line) {
    std::vector<std::string> f;
    std::string cur;
    std::istringstream in(line);
    while (std::getline(in, cur, ',')) f.push_back(cur);
    if (!line.empty() && line.back() == ',') f.emplace_back();
    return f;
}

}  // namespace

double densest_cluster_centre(std::vector<double> values, double width_m) {
    if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
    std::sort(values.begin(), values.end());
    std::size_t best_i = 0, best_n = 0;
    for (std::size_t i = 0, j = 0; i < values.size(); ++i) {
        while (j < values.size() && values[j] <= values[i] + width_m) ++j;
        if (j - i > best_n) {
            best_n = j - i;
            best_i = i;
        }
    }
    double sum = 0;
    for (std::size_t k = best_i; k < best_i + best_n; ++k) sum += values[k];
    return sum / static_cast<double>(best_n);
}

std::vector<RangeErrorSample> range_errors(const ut::gnss::ObsFile &obs, const ut::gnss::EphemerisStore &store,
                                           const ut::gnss::Truth &truth, const std::vector<ut::gnss::System> &systems,
                                           double elevation_mask_deg) {
    struct Raw {
        RangeErrorSample s;
        double residual_m;
        std::size_t epoch;
    };
    std::vector<Raw> raw;
    if (obs.epochs.empty()) return {};
    const ut::gnss::GpsTime t0 = obs.epochs.front().time;
    const auto &klob = store.klobuchar();
    std::vector<double> gps_clock(obs.epochs.size(), std::numeric_limits<double>::quiet_NaN());
    for (std::size_t k = 0; k < obs.epochs.size(); ++k) {
        const auto &ep = obs.epochs[k];
        const auto r_opt = truth.position_at(ep.time);
        if (!r_opt) continue;
        const Eigen::Vector3d r = *r_opt;
        const ut::Geodetic g = ut::ecef_to_geodetic(r);
        std::vector<double> gps_res;
        for (const auto &so : ep.sats) {
            if (std::find(systems.begin(), systems.end(), so.sat.system) == systems.end()) continue;
            ut::gnss::SatState st;
            double tau = 0.0;
            if (ut::gnss::state_at_transmission(store, so.sat, ep.time, so.pseudorange_m, &st, &tau) !=
                ut::gnss::EphemerisStatus::Ok)
                continue;
            Eigen::Vector3d pos = st.pos_ecef_m;
            for (int it = 0; it < 2; ++it) {
                pos = ut::gnss::rotate_to_reception_frame(st.pos_ecef_m, tau);
                tau = (pos - r).norm() / ut::kSpeedOfLight_m_s;
            }
            const ut::AzEl ae = ut::azimuth_elevation(r, g, pos);
            const double el_deg = ae.elevation_rad * 180.0 / kPi;
            if (el_deg < elevation_mask_deg) continue;
            const int channel = so.has_glonass_channel ? so.glonass_channel : st.glonass_channel;
            const double f_hz = ut::gnss::reference_frequency_hz(so.sat.system, channel);
            double iono = ut::gnss::klobuchar_delay_m(klob, ep.time, g.lat_rad, g.lon_rad, ae.azimuth_rad,
                                                      ae.elevation_rad);
            if (!std::isfinite(iono)) iono = 0.0;
            iono *= (kL1Hz / f_hz) * (kL1Hz / f_hz);
            const double tropo = ut::gnss::saastamoinen_delay_m(g.lat_rad, g.height_m, ae.elevation_rad);
            const double residual = so.pseudorange_m - (pos - r).norm() +
                                    ut::kSpeedOfLight_m_s * (st.clock_bias_s - st.group_delay_s) - iono - tropo;
            Raw rw;
            rw.s.t_s = ep.time - t0;
            rw.s.sat = so.sat;
            rw.s.el_deg = el_deg;
            rw.s.cn0_dbhz = so.cn0_dbhz;
            rw.residual_m = residual;
            rw.epoch = k;
            raw.push_back(rw);
            if (so.sat.system == ut::gnss::System::Gps) gps_res.push_back(residual);
        }
        if (gps_res.size() >= 3) gps_clock[k] = densest_cluster_centre(gps_res);
    }
    // Each further system: its offset from the GPS clock, constant over the drive.
    std::map<ut::gnss::System, double> offset{{ut::gnss::System::Gps, 0.0}};
    for (auto sys : systems) {
        if (sys == ut::gnss::System::Gps) continue;
        std::vector<double> d;
        for (std::size_t k = 0; k < obs.epochs.size(); ++k) {
            if (!std::isfinite(gps_clock[k])) continue;
            std::vector<double> res;
            for (const auto &rw : raw)
                if (rw.epoch == k && rw.s.sat.system == sys) res.push_back(rw.residual_m - gps_clock[k]);
            if (res.size() >= 2) d.push_back(densest_cluster_centre(res));
        }
        if (!d.empty()) offset[sys] = densest_cluster_centre(d, 5.0);
    }
    std::vector<RangeErrorSample> out;
    for (const auto &rw : raw) {
        if (!std::isfinite(gps_clock[rw.epoch]) || !offset.count(rw.s.sat.system)) continue;
        RangeErrorSample s = rw.s;
        s.error_m = rw.residual_m - gps_clock[rw.epoch] - offset[rw.s.sat.system];
        out.push_back(s);
    }
    return out;
}

std::vector<PositionRow> read_position_rows(const std::string &path, const std::string &mode,
                                            const ut::gnss::GpsTime &t0) {
    std::ifstream in(path);
    if (!in) throw std::runtime_error("cannot open '" + path + "'");
    std::string line;
    if (!std::getline(in, line)) throw std::runtime_error("'" + path + "' is empty");
    const auto head = split_csv(line);
    auto col = [&](const char *name) -> std::size_t {
        for (std::size_t i = 0; i < head.size(); ++i)
            if (head[i] == name) return i;
        throw std::runtime_error("'" + path + "' has no column " + name);
    };
    const std::size_t c_week = col("gps_week"), c_tow = col("tow_s"), c_mode = col("mode"),
                      c_status = col("status"), c_err = col("err_h_m");
    std::vector<PositionRow> out;
    while (std::getline(in, line)) {
        const auto f = split_csv(line);
        if (f.size() <= std::max({c_week, c_tow, c_mode, c_status, c_err})) continue;
        if (f[c_mode] != mode || f[c_status] != "ok" || f[c_err].empty()) continue;
        const ut::gnss::GpsTime t{std::atoi(f[c_week].c_str()), std::atof(f[c_tow].c_str())};
        out.push_back({t - t0, std::atof(f[c_err].c_str())});
    }
    return out;
}

double percentile(std::vector<double> v, double p) {
    if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
    std::sort(v.begin(), v.end());
    const double x = p * static_cast<double>(v.size() - 1);
    const auto i = static_cast<std::size_t>(std::floor(x));
    if (i + 1 >= v.size()) return v.back();
    return v[i] + (x - static_cast<double>(i)) * (v[i + 1] - v[i]);
}

RealismFigures realism_figures(const std::vector<double> &epoch_times_s, const std::vector<RangeErrorSample> &ranges,
                               const std::vector<PositionRow> &standard, const std::vector<PositionRow> &rtklib,
                               double from_s, double to_s) {
    // Positions are matched to epochs within 5 ms (RTKLIB tags the clock-corrected time).
    auto inside = [&](double t) { return t >= from_s - 0.005 && t < to_s - 0.005; };
    RealismFigures f;
    for (double t : epoch_times_s) f.epochs += inside(t);
    std::vector<double> h;
    for (const auto &r : standard)
        if (inside(r.t_s)) h.push_back(r.err_h_m);
    f.standard_solved = static_cast<long>(h.size());
    f.standard_h50_m = percentile(h, 0.5);
    f.standard_h95_m = percentile(h, 0.95);
    h.clear();
    for (const auto &r : rtklib)
        if (inside(r.t_s)) h.push_back(r.err_h_m);
    f.rtklib_solved = static_cast<long>(h.size());
    f.rtklib_availability = f.epochs ? static_cast<double>(h.size()) / static_cast<double>(f.epochs) : 0.0;
    f.rtklib_h50_m = percentile(h, 0.5);
    f.rtklib_h95_m = percentile(h, 0.95);
    f.bands = {{"<25", -1e9, 25}, {"25-32", 25, 32}, {"32-38", 32, 38}, {"38-44", 38, 44}, {">=44", 44, 1e9}};
    std::vector<std::vector<double>> band(f.bands.size());
    std::map<double, int> over10_at;  // epoch time -> count
    long o10 = 0, o30 = 0, o100 = 0;
    for (const auto &s : ranges) {
        if (!inside(s.t_s)) continue;
        const double a = std::abs(s.error_m);
        ++f.ranges;
        o10 += a > 10;
        o30 += a > 30;
        o100 += a > 100;
        over10_at[s.t_s] += a > 10;
        for (std::size_t b = 0; b < f.bands.size(); ++b)
            if (s.cn0_dbhz >= f.bands[b].lo_dbhz && s.cn0_dbhz < f.bands[b].hi_dbhz) band[b].push_back(a);
    }
    const double n = static_cast<double>(std::max<long>(1, f.ranges));
    f.share_over_10 = static_cast<double>(o10) / n;
    f.share_over_30 = static_cast<double>(o30) / n;
    f.share_over_100 = static_cast<double>(o100) / n;
    std::vector<double> per_epoch;
    for (const auto &e : over10_at) per_epoch.push_back(e.second);
    f.over10_per_epoch_median = percentile(per_epoch, 0.5);
    for (std::size_t b = 0; b < f.bands.size(); ++b) {
        f.bands[b].count = static_cast<long>(band[b].size());
        f.bands[b].median_abs_m = percentile(band[b], 0.5);
    }
    return f;
}

}  // namespace ut::sim
