// utrench-predict: where and when the trench model says positioning works, over a trench
// map and a time window (see tools/README.md and docs/skymask.md).
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "urbantrench_tools/cli.hpp"
#include "outputs.hpp"
#include "plot_common.hpp"
#include "run.hpp"
#include "sky.hpp"
#include "stations.hpp"
#include "table_io.hpp"
#include "ut/gnss/rinex_nav.hpp"

namespace {

const char *kUsage =
    "usage: utrench-predict --map MAP.gpkg (--nav FILE ... | --walker) -o DIR [options]\n"
    "  --map PATH             trench map (utrench-extract)\n"
    "  --bbox W,S,E,N         only arcs with a vertex inside (degrees)\n"
    "  --nav PATH             RINEX navigation file (repeat for more)\n"
    "  --walker               a generated GPS-like Walker 24/6/2 constellation instead\n"
    "  --start 'Y-M-D h:m:s'  GPST start (default: the day of the navigation files, 00:00)\n"
    "  --duration-h H         window length (default 24)\n"
    "  --step-s S             time step (default 300)\n"
    "  --systems LETTERS      constellations, RINEX letters (default GRECJ)\n"
    "  --antenna-height-m H   antenna above the road (default 1.5)\n"
    "  --mask-deg D           elevation mask (default 5)\n"
    "  --spacing-m S          station spacing (default: the map's own 5 m stations)\n"
    "  --offsets-m A[,B...]   lateral offsets from the axis, + left (default 0)\n"
    "  --alert-limit-m L      horizontal alert limit (default 40)\n"
    "  --ground-height-m H    ellipsoidal height of the roads (default 0)\n"
    "  --station ARC:INDEX    per-epoch table of this station (default: the first station)\n"
    "  --png KEY[,KEY...]     maps to draw (default los.median,pdop.median,share_utpl_h_ok);\n"
    "                         KEY = STAT.median|p05|p95 or share_pdop_ok|share_utpl_h_ok|share_hpl_ok,\n"
    "                         STAT = in_view los one_reflection two_reflections blocked hdop vdop pdop hpl_m utpl_h_m\n"
    "  --credit TEXT          data credit on the maps (default OpenStreetMap's)\n"
    "  --azel-cell-m M        satellite az/el per cell of this size, 0 at each station (default 500)\n"
    "  --threads N            worker threads (default 2)\n"
    "  --no-progress          no progress bar\n";

using ut::cli::UsageError;

std::vector<std::string> split(const std::string &text) {
    std::vector<std::string> out;
    std::stringstream ss(text);
    std::string item;
    while (std::getline(ss, item, ','))
        if (!item.empty()) out.push_back(item);
    return out;
}

void progress_bar(std::size_t done, std::size_t total) {
    const int width = 40;
    const int filled = total ? static_cast<int>(width * done / total) : width;
    std::fprintf(stderr, "\r  stations [%.*s%*s] %zu/%zu", filled, "########################################",
                 width - filled, "", done, total);
    if (done >= total) std::fprintf(stderr, "\n");
    std::fflush(stderr);
}

int run(int argc, char **argv) {
    std::string map_path, out_dir, start_text, credit = "Map data \xC2\xA9 OpenStreetMap contributors, ODbL";
    std::vector<std::string> nav_paths;
    bool walker = false, progress = isatty(2) != 0;
    double duration_h = 24.0, step_s = 300.0, spacing_m = 0.0;
    std::string systems = "GRECJ", station_text, png_text = "los.median,pdop.median,share_utpl_h_ok";
    ut::predict::PredictConfig cfg;
    ut::predict::RunOptions opt;
    ut::predict::BBox bbox;
    ut::cli::Args args(argc, argv);
    while (args.next()) {
        if (args.is("--map")) map_path = args.value();
        else if (args.is("-o")) out_dir = args.value();
        else if (args.is("--nav")) nav_paths.push_back(args.value());
        else if (args.is("--walker")) walker = true;
        else if (args.is("--start")) start_text = args.value();
        else if (args.is("--duration-h")) duration_h = args.number();
        else if (args.is("--step-s")) step_s = args.number();
        else if (args.is("--systems")) systems = args.value();
        else if (args.is("--antenna-height-m")) cfg.solver.antenna_height_m = args.number();
        else if (args.is("--mask-deg")) cfg.solver.elevation_mask_deg = args.number();
        else if (args.is("--spacing-m")) spacing_m = args.number();
        else if (args.is("--offsets-m")) opt.offsets_m = args.numbers();
        else if (args.is("--alert-limit-m")) cfg.alert_limit_m = args.number();
        else if (args.is("--ground-height-m")) opt.ground_height_m = args.number();
        else if (args.is("--station")) station_text = args.value();
        else if (args.is("--png")) png_text = args.value();
        else if (args.is("--credit")) credit = args.value();
        else if (args.is("--azel-cell-m")) opt.azel_cell_m = args.number();
        else if (args.is("--threads")) opt.threads = static_cast<int>(args.integer_in(1, 256));
        else if (args.is("--no-progress")) progress = false;
        else if (args.is("--bbox")) {
            const auto b = args.numbers();
            if (b.size() != 4 || !(b[0] < b[2]) || !(b[1] < b[3])) throw UsageError{"--bbox needs W,S,E,N with W < E, S < N"};
            bbox = {b[0], b[1], b[2], b[3]};
        } else if (args.is("-h") || args.is("--help")) {
            std::cout << kUsage;
            return 0;
        } else
            args.unknown();
    }
    if (map_path.empty()) throw UsageError{"--map is required"};
    if (out_dir.empty()) throw UsageError{"-o is required"};
    if (walker == !nav_paths.empty()) throw UsageError{"give --nav files or --walker (one of them)"};
    if (!(duration_h > 0.0) || !(step_s > 0.0)) throw UsageError{"--duration-h and --step-s must be > 0"};
    if (duration_h * 3600.0 / step_s > 1e6) throw UsageError{"more than a million epochs: a larger --step-s"};
    if (!(cfg.solver.antenna_height_m >= 0.0 && cfg.solver.antenna_height_m <= 10.0))
        throw UsageError{"--antenna-height-m must be in [0, 10]"};
    if (!(cfg.solver.elevation_mask_deg >= 0.0 && cfg.solver.elevation_mask_deg < 90.0))
        throw UsageError{"--mask-deg must be in [0, 90)"};
    if (!(cfg.alert_limit_m > 0.0)) throw UsageError{"--alert-limit-m must be > 0"};
    if (opt.threads < 1 || opt.threads > 256) throw UsageError{"--threads must be in [1, 256]"};
    std::vector<ut::gnss::System> sys;
    for (const char c : systems) {
        const auto s = ut::gnss::system_from_letter(c);
        ut_constellation uc;
        if (!s || c == ' ' || !ut::predict::to_constellation(*s, &uc)) throw UsageError{std::string("unknown system letter '") + c + "'"};
        sys.push_back(*s);
    }
    std::vector<ut::predict::MapSpec> maps;
    for (const auto &key : split(png_text)) {
        ut::predict::Unit probe;
        double v = 0.0;
        if (!ut::predict::map_value(probe, key, &v)) throw UsageError{"unknown --png key '" + key + "'"};
        maps.push_back({key, "", credit});
    }

    const auto t0 = std::chrono::steady_clock::now();
    // Sky.
    ut::gnss::GpsTime start;
    std::vector<ut::predict::SkyEpoch> sky;
    std::string sky_desc;
    long missing = 0;
    auto parse_start = [&](ut::gnss::GpsTime *t) {
        int y, mo, d, h, mi;
        double s;
        if (std::sscanf(start_text.c_str(), "%d-%d-%d %d:%d:%lf", &y, &mo, &d, &h, &mi, &s) != 6)
            throw UsageError{"--start needs 'YYYY-MM-DD hh:mm:ss'"};
        *t = ut::gnss::GpsTime::from_calendar(y, mo, d, h, mi, s);
    };
    if (walker) {
        if (start_text.empty()) start_text = "2016-06-06 00:00:00";
        parse_start(&start);
        sky = ut::predict::sky_walker(start, duration_h * 3600.0, step_s);
        sky_desc = "generated GPS-like Walker 24/6/2 constellation";
        cfg.solver.klobuchar_valid = 0;
    } else {
        ut::gnss::EphemerisStore store;
        std::vector<double> toes;
        for (const auto &p : nav_paths) {
            ut::gnss::Diagnostics diag;
            const ut::gnss::NavData nav = ut::gnss::read_rinex_nav(p, &diag);
            for (const auto &k : nav.kepler) toes.push_back(k.toe.seconds());
            for (const auto &g : nav.glonass) toes.push_back(g.toe.seconds());
            store.add(nav);
            if (diag.warning_count) std::cerr << "utrench-predict: " << p << ": " << diag.warning_count << " warnings\n";
        }
        if (store.size() == 0) throw std::runtime_error("no usable ephemeris in the navigation file(s)");
        if (start_text.empty()) {
            std::nth_element(toes.begin(), toes.begin() + static_cast<std::ptrdiff_t>(toes.size() / 2), toes.end());
            const double mid_s = toes[toes.size() / 2];
            const double day_s = std::floor(mid_s / 86400.0) * 86400.0;
            start.week = static_cast<int>(std::floor(day_s / ut::gnss::kSecondsPerWeek));
            start.tow_s = day_s - start.week * ut::gnss::kSecondsPerWeek;
        } else {
            parse_start(&start);
        }
        sky = ut::predict::sky_from_nav(store, sys, start, duration_h * 3600.0, step_s, &missing);
        cfg.solver.klobuchar_valid = store.klobuchar().valid ? 1 : 0;
        sky_desc = "broadcast ephemeris (" + std::to_string(nav_paths.size()) + " file(s))";
    }
    const auto t_sky = std::chrono::steady_clock::now();

    // Map and stations.
    ut_map *map = nullptr;
    const ut_status ms = ut_map_open(map_path.c_str(), &map);
    if (ms != UT_OK) throw std::runtime_error(map_path + ": " + ut_status_str(ms));
    std::map<std::string, long> warnings;
    std::vector<ut::predict::Station> stations;
    try {
        const auto arcs = ut::predict::read_arcs(map_path, bbox);
        stations = ut::predict::make_stations(map, arcs, spacing_m, &warnings);
        std::cerr << "utrench-predict: " << arcs.size() << " arcs, " << stations.size() << " stations, "
                  << opt.offsets_m.size() << " offset(s), " << sky.size() << " epochs, " << sky_desc << "\n";
    } catch (...) {
        ut_map_close(map);
        throw;
    }
    ut_map_close(map);
    if (stations.empty()) throw std::runtime_error("no station in the map (or inside --bbox)");
    if (!station_text.empty()) {
        long long arc = 0;
        int idx = 0;
        if (std::sscanf(station_text.c_str(), "%lld:%d", &arc, &idx) != 2) throw UsageError{"--station needs ARC_ID:INDEX"};
        opt.series_arc_id = arc, opt.series_index = idx;
    } else {
        opt.series_arc_id = stations[0].arc_id, opt.series_index = stations[0].index;
    }
    const auto t_stations = std::chrono::steady_clock::now();

    const auto result = ut::predict::run_prediction(stations, sky, cfg, opt,
                                                    progress ? std::function<void(std::size_t, std::size_t)>(progress_bar)
                                                             : std::function<void(std::size_t, std::size_t)>());
    const auto t_run = std::chrono::steady_clock::now();
    for (const auto &w : result.warnings) warnings[w.first] += w.second;
    if (missing) warnings["satellite-epoch without a usable ephemeris, skipped"] += missing;

    std::filesystem::create_directories(out_dir);
    ut::predict::write_geopackage(out_dir + "/predict.gpkg", stations, result, cfg);
    if (result.series_unit == SIZE_MAX) {
        ++warnings["--station not found: no per-epoch table"];
    } else {
        const auto &st = stations[result.units[result.series_unit].station];
        ut::predict::write_series_csv(out_dir + "/station_" + std::to_string(st.arc_id) + "_" + std::to_string(st.index) + ".csv",
                                      st, result.units[result.series_unit].offset_m, sky, result.series);
    }
    for (auto &m : maps) {
        char title[256];
        std::snprintf(title, sizeof title, "%s over %.0f h at %.0f s steps, %s", m.key.c_str(), duration_h, step_s,
                      walker ? "Walker constellation" : "broadcast constellation");
        m.title = title;
        std::string stem = m.key;
        for (char &c : stem)
            if (c == '.') c = '_';
        ut::predict::write_map(out_dir + "/map_" + stem, stations, result, m);
    }
    const auto t_out = std::chrono::steady_clock::now();

    auto secs = [](auto a, auto b) { return std::chrono::duration<double>(b - a).count(); };
    const double run_s = secs(t_stations, t_run);
    std::ostringstream summary;
    summary << "stations " << stations.size() << "\noffsets " << opt.offsets_m.size() << "\nepochs " << sky.size()
            << "\nsatellite_evaluations " << result.satellite_evaluations << "\nthreads " << opt.threads
            << "\nsky_s " << secs(t0, t_sky) << "\nstations_s " << secs(t_sky, t_stations) << "\npredict_s " << run_s
            << "\noutputs_s " << secs(t_run, t_out) << "\ntotal_s " << secs(t0, t_out)
            << "\nstation_sat_epochs_per_s " << (run_s > 0 ? static_cast<double>(result.satellite_evaluations) / run_s : 0.0) << "\n";
    for (const auto &w : warnings) summary << "warning " << w.second << " " << w.first << "\n";
    ut_report::write_file_atomic(out_dir + "/summary.txt", summary.str());
    std::cerr << summary.str();
    return 0;
}

}  // namespace

int main(int argc, char **argv) {
    return ut::cli::guarded_main("utrench-predict", kUsage, 2, argc, argv, run, [] { ut_report::release_font_caches(); });
}
