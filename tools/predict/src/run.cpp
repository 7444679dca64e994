#include "run.hpp"

#include <chrono>
#include <cmath>
#include <mutex>
#include <thread>
#include <unordered_map>

namespace ut::predict {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kRadPerDeg = kPi / 180.0;
constexpr double kEarthRadius_m = 6371008.8;
}  // namespace

const char *stat_name(int stat) {
    static const char *names[kNumStats] = {"in_view", "los",  "one_reflection", "two_reflections", "blocked",
                                           "hdop",    "vdop", "pdop",           "hpl_m",           "utpl_h_m"};
    return stat >= 0 && stat < kNumStats ? names[stat] : "?";
}

double stat_value(const EpochPrediction &p, int stat) {
    switch (stat) {
        case kInView:
            return p.in_view;
        case kLos:
            return p.los;
        case kOne:
            return p.one_reflection;
        case kTwo:
            return p.two_reflections;
        case kBlocked:
            return p.blocked;
        case kHdop:
            return p.hdop;
        case kVdop:
            return p.vdop;
        case kPdop:
            return p.pdop;
        case kHpl:
            return p.hpl_m;
        case kUtplH:
            return p.utpl_h_m;
        default:
            return std::nan("");
    }
}

Summary summarise(const std::vector<EpochPrediction> &series, const PredictConfig &cfg) {
    Summary s{};
    std::vector<double> v;
    v.reserve(series.size());
    for (int k = 0; k < kNumStats; ++k) {
        v.clear();
        for (const auto &p : series) v.push_back(stat_value(p, k));
        s.median[k] = quantile(v, 0.5);
        s.p05[k] = quantile(v, 0.05);
        s.p95[k] = quantile(v, 0.95);
    }
    long pdop_ok = 0, utpl_ok = 0, hpl_ok = 0;
    for (const auto &p : series) {
        // A NaN (no solution) fails every comparison: unavailable.
        pdop_ok += p.pdop < cfg.pdop_threshold;
        utpl_ok += p.utpl_h_m < cfg.alert_limit_m;
        hpl_ok += p.hpl_m < cfg.alert_limit_m;
    }
    const double n = series.empty() ? 1.0 : static_cast<double>(series.size());
    s.share_pdop_ok = static_cast<double>(pdop_ok) / n;
    s.share_utpl_h_ok = static_cast<double>(utpl_ok) / n;
    s.share_hpl_ok = static_cast<double>(hpl_ok) / n;
    return s;
}

RunResult run_prediction(const std::vector<Station> &stations, const std::vector<SkyEpoch> &sky,
                         const PredictConfig &cfg, const RunOptions &opt,
                         const std::function<void(std::size_t, std::size_t)> &progress) {
    RunResult r;
    const std::size_t n_off = opt.offsets_m.size();
    r.units.resize(stations.size() * n_off);
    for (std::size_t i = 0; i < stations.size(); ++i)
        for (std::size_t o = 0; o < n_off; ++o) {
            Unit &u = r.units[i * n_off + o];
            u.station = i;
            u.offset_m = opt.offsets_m[o];
            const ut_trench &t = stations[i].street.trench;
            u.valid = u.offset_m > -t.w_right_m && u.offset_m < t.w_left_m;
            if (!u.valid) ++r.warnings["station/offset outside its trench, skipped"];
            if (stations[i].arc_id == opt.series_arc_id && stations[i].index == opt.series_index && o == 0)
                r.series_unit = i * n_off + o;
        }

    // Skies per grid cell: the cell of a station is its position rounded to azel_cell_m.
    const double mask = cfg.solver.elevation_mask_deg;
    std::vector<std::int64_t> cell_of(stations.size(), -1);
    std::vector<std::vector<std::vector<PreparedSat>>> cell_sky;  // [cell][epoch]
    if (opt.azel_cell_m > 0.0 && !stations.empty()) {
        const double lat0 = stations[0].point.lat_deg;
        const double m_per_deg_lat = kEarthRadius_m * kRadPerDeg;
        const double m_per_deg_lon = m_per_deg_lat * std::cos(lat0 * kRadPerDeg);
        std::unordered_map<std::int64_t, std::int64_t> index;
        std::vector<std::pair<double, double>> centres;
        for (std::size_t i = 0; i < stations.size(); ++i) {
            const auto ix = static_cast<std::int64_t>(std::floor(stations[i].point.lon_deg * m_per_deg_lon / opt.azel_cell_m));
            const auto iy = static_cast<std::int64_t>(std::floor(stations[i].point.lat_deg * m_per_deg_lat / opt.azel_cell_m));
            const std::int64_t key = ix * 100000007LL + iy;
            auto it = index.find(key);
            if (it == index.end()) {
                it = index.emplace(key, static_cast<std::int64_t>(centres.size())).first;
                centres.emplace_back((static_cast<double>(iy) + 0.5) * opt.azel_cell_m / m_per_deg_lat,
                                     (static_cast<double>(ix) + 0.5) * opt.azel_cell_m / m_per_deg_lon);
            }
            cell_of[i] = it->second;
        }
        cell_sky.resize(centres.size());
        for (std::size_t c = 0; c < centres.size(); ++c) {
            const LocalFrame frame(centres[c].first, centres[c].second, opt.ground_height_m + cfg.solver.antenna_height_m);
            cell_sky[c].resize(sky.size());
            std::vector<SkySat> sats;
            for (std::size_t e = 0; e < sky.size(); ++e) {
                frame.sky(sky[e], mask, &sats);
                prepare_sky(sats.data(), sats.size(), cfg, &cell_sky[c][e]);
            }
        }
    }

    std::atomic<std::size_t> next{0}, done{0};
    std::atomic<std::int64_t> evaluations{0};
    std::mutex warn_mutex;
    auto worker = [&]() {
        std::vector<EpochPrediction> series(sky.size());
        std::vector<SkySat> local;
        std::int64_t evals = 0;
        std::map<std::string, long> warns;
        for (;;) {
            const std::size_t i = next.fetch_add(1);
            if (i >= stations.size()) break;
            const Station &st = stations[i];
            const LocalFrame frame(st.point.lat_deg, st.point.lon_deg, opt.ground_height_m + cfg.solver.antenna_height_m);
            // Without cells each station has its own skies, prepared once for all its offsets.
            std::vector<std::vector<PreparedSat>> own_sky;
            if (cell_of[i] < 0) {
                own_sky.resize(sky.size());
                for (std::size_t e = 0; e < sky.size(); ++e) {
                    frame.sky(sky[e], mask, &local);
                    prepare_sky(local.data(), local.size(), cfg, &own_sky[e]);
                }
            }
            for (std::size_t o = 0; o < n_off; ++o) {
                Unit &u = r.units[i * n_off + o];
                if (!u.valid) continue;
                StationStreet street = st.street;
                street.lateral_offset_m = u.offset_m;
                for (std::size_t e = 0; e < sky.size(); ++e) {
                    const std::vector<PreparedSat> &sats =
                        cell_of[i] >= 0 ? cell_sky[static_cast<std::size_t>(cell_of[i])][e] : own_sky[e];
                    series[e] = predict_epoch(street, sats.data(), sats.size(), cfg);
                    evals += static_cast<std::int64_t>(sats.size());
                    if (series[e].status != 0) ++warns["satellite the SDK could not classify"];
                }
                u.summary = summarise(series, cfg);
                if (i * n_off + o == r.series_unit) r.series = series;
            }
            done.fetch_add(1);
        }
        evaluations.fetch_add(evals);
        std::lock_guard<std::mutex> lock(warn_mutex);
        for (const auto &w : warns) r.warnings[w.first] += w.second;
    };
    const int n_threads = std::max(1, opt.threads);
    std::vector<std::thread> pool;
    for (int t = 1; t < n_threads; ++t) pool.emplace_back(worker);
    if (progress) {
        std::thread last(worker);
        while (done.load() < stations.size()) {
            progress(done.load(), stations.size());
            std::this_thread::sleep_for(std::chrono::milliseconds(100));
        }
        last.join();
        progress(stations.size(), stations.size());
    } else {
        worker();
    }
    for (auto &t : pool) t.join();
    r.satellite_evaluations = evaluations.load();
    return r;
}

}  // namespace ut::predict
