// utrench-skymask: the trench's LOS/NLOS call against the skymask ray-cast from the same
// buildings (tools/sim/skymask.hpp), over every station of a map and a day (--city), or
// along a real drive against labelled NLOS satellites and real range errors (--drive).
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "urbantrench_tools/cli.hpp"
#include "range_error.hpp"
#include "run.hpp"
#include "scene.hpp"
#include "scene_from_layers.hpp"
#include "skymask.hpp"
#include "sky.hpp"
#include "stations.hpp"
#include "table_io.hpp"
#include "urbantrench/extract/layers.hpp"
#include "ut/gnss/rinex_nav.hpp"

namespace {

const char *kUsage =
    "usage: utrench-skymask --map MAP.gpkg (--osm PBF | --buildings PATH[:LAYER] --roads PATH[:LAYER])\n"
    "                       (--city (--nav FILE ... | --walker) | --drive) -o DIR [options]\n"
    "  --height-field F       building height field (as utrench-extract)\n"
    "  --city                 every station of the map over a time window\n"
    "    --start, --duration-h (24), --step-s (300), --systems (GREC), --spacing-m (map's)\n"
    "  --drive                a real drive: --input LIBRSF_INPUT --gt LIBRSF_GT [--labels CSV --nav FILE ...]\n"
    "  --antenna-height-m H   (default 1.5)    --mask-deg D (default 5 city, 10 drive)\n"
    "  --radius-m R           skymask radius (default 500)\n"
    "  --credit TEXT          data credit printed with the tables\n"
    "  --threads N            stations compared in parallel, --city (default 2)\n";

using ut::cli::UsageError;
constexpr double kPi = 3.14159265358979323846;
constexpr double kRadPerDeg = kPi / 180.0;

struct Tally {
    long both_los = 0, trench_los_sky_nlos = 0, trench_nlos_sky_los = 0, both_nlos = 0;
    long total() const { return both_los + trench_los_sky_nlos + trench_nlos_sky_los + both_nlos; }
    double agreement() const { return total() ? double(both_los + both_nlos) / double(total()) : NAN; }
    void add(bool trench_los, bool sky_los) {
        if (trench_los && sky_los) ++both_los;
        else if (trench_los) ++trench_los_sky_nlos;
        else if (sky_los) ++trench_nlos_sky_los;
        else ++both_nlos;
    }
    void merge(const Tally &o) {
        both_los += o.both_los, trench_los_sky_nlos += o.trench_los_sky_nlos;
        trench_nlos_sky_los += o.trench_nlos_sky_los, both_nlos += o.both_nlos;
    }
};

std::string pct(double share) {
    char b[32];
    std::snprintf(b, sizeof b, "%.1f %%", 100.0 * share);
    return std::isfinite(share) ? b : "-";
}

std::string tally_row(const std::string &name, const Tally &t) {
    const double n = static_cast<double>(std::max(1L, t.total()));
    std::ostringstream o;
    o << "| " << name << " | " << t.total() << " | " << pct(t.agreement()) << " | " << pct(double(t.both_los) / n) << " | "
      << pct(double(t.both_nlos) / n) << " | " << pct(double(t.trench_los_sky_nlos) / n) << " | "
      << pct(double(t.trench_nlos_sky_los) / n)
      << " |\n";
    return o.str();
}
const char *kTallyHeader =
    "| stations | satellite-epochs | agreement | both LOS | both NLOS | trench LOS, skymask NLOS | trench NLOS, skymask LOS |\n"
    "|---|---:|---:|---:|---:|---:|---:|\n";

double median_of(std::vector<double> v) {
    if (v.empty()) return NAN;
    return ut::predict::quantile(v, 0.5);
}

// conf[model][predicted NLOS][reference NLOS], model 0 the trench, 1 the skymask.
void confusion_table(std::ostream &md, const long conf[2][2][2], const char *ref_los, const char *ref_nlos) {
    md << "| model | " << ref_los << ", predicted LOS | " << ref_los << ", predicted NLOS | " << ref_nlos
       << ", predicted LOS | " << ref_nlos << ", predicted NLOS | accuracy | NLOS recall | NLOS precision |\n"
       << "|---|---:|---:|---:|---:|---:|---:|---:|\n";
    const char *names[2] = {"trench", "skymask"};
    for (int k = 0; k < 2; ++k) {
        const long ll = conf[k][0][0], ln = conf[k][1][0], nl = conf[k][0][1], nn = conf[k][1][1];
        const double n = double(std::max(1L, ll + ln + nl + nn));
        md << "| " << names[k] << " | " << ll << " | " << ln << " | " << nl << " | " << nn << " | " << pct(double(ll + nn) / n)
           << " | " << pct(nl + nn ? double(nn) / double(nl + nn) : NAN) << " | "
           << pct(ln + nn ? double(nn) / double(ln + nn) : NAN) << " |\n";
    }
}

constexpr double kRealNlos_m = 10.0;  // a real range error beyond this is taken as NLOS

using ut::predict::consensus_clock;
using ut::predict::geometric_range_m;

struct Buildings {
    ut::extract::LayerData data;
    ut::sim::Scene scene;
};

Buildings load_buildings(const ut::extract::LayerOptions &layers) {
    Buildings b;
    b.data = ut::extract::read_layers(layers);
    std::vector<ut::sim::Building> sb;
    for (const auto &src : b.data.buildings) sb.push_back(ut::sim::building_from_layers(src));
    b.scene = ut::sim::Scene(std::move(sb));
    return b;
}

bool trench_los(const ut::predict::StationStreet &st, double antenna_m, double az, double el, double *el_los) {
    ut_classification c;
    if (ut_classify(&st.trench, st.street_azimuth_deg, antenna_m, st.lateral_offset_m, az, el, &c) != UT_OK) return false;
    if (el_los) *el_los = c.el_los_deg;
    return c.path == UT_PATH_LOS;
}

// ---------------------------------------------------------------------------------------
int run_city(const std::string &map_path, const Buildings &b, const std::vector<ut::predict::SkyEpoch> &sky,
             double antenna_m, double mask_deg, double radius_m, double spacing_m, int threads,
             const std::string &out_dir, const std::string &credit) {
    ut_map *map = nullptr;
    if (ut_map_open(map_path.c_str(), &map) != UT_OK) throw std::runtime_error("cannot open " + map_path);
    std::map<std::string, long> warnings;
    const auto arcs = ut::predict::read_arcs(map_path, {});
    const auto stations = ut::predict::make_stations(map, arcs, spacing_m, &warnings);
    ut_map_close(map);
    std::map<std::int64_t, double> arc_len;
    for (const auto &a : arcs) arc_len[a.arc_id] = ut::predict::polyline_length_m(a.points);

    // One station's comparison over the whole window; stations are independent, so they
    // run on a pool and are merged in station order (the output does not depend on it).
    struct StationResult {
        Tally t;
        long causes[5] = {};  // open side, taller behind, missed other, set back, false other
        bool near_node = false, inside = false;
        double horizon_diff_deg = 0.0;  // median |trench el01 - skymask| over the bins
    };
    auto compare_station = [&](const ut::predict::Station &st, std::vector<ut::predict::SkySat> *sats) {
        StationResult r;
        const ut::extract::XY xy = b.data.frame.from_lonlat(st.point.lon_deg, st.point.lat_deg);
        const ut::sim::Skymask mask = ut::sim::compute_skymask(b.scene, Eigen::Vector3d(xy.x_m, xy.y_m, antenna_m), radius_m);
        const double len = arc_len.at(st.arc_id);
        r.near_node = std::min(st.along_m, len - st.along_m) < 15.0;
        r.inside = mask.inside_building;
        std::vector<double> diffs;
        for (int k = 0; k < ut::sim::Skymask::kBins; ++k) {
            double el01 = 0.0;
            trench_los(st.street, antenna_m, k + 0.5, 45.0, &el01);
            diffs.push_back(std::fabs(el01 - mask.el_deg[static_cast<std::size_t>(k)]));
        }
        r.horizon_diff_deg = median_of(diffs);
        const ut::predict::LocalFrame frame(st.point.lat_deg, st.point.lon_deg, antenna_m);
        for (const auto &e : sky) {
            frame.sky(e, mask_deg, sats);
            for (const auto &s : *sats) {
                double el01 = 0.0;
                const bool tl = trench_los(st.street, antenna_m, s.az_deg, s.el_deg, &el01);
                const bool sl = ut::sim::skymask_los(mask, s.az_deg, s.el_deg);
                r.t.add(tl, sl);
                if (mask.inside_building || tl == sl) continue;
                const double sky_el = mask.el_deg[static_cast<std::size_t>(ut::sim::skymask_bin(s.az_deg))];
                if (tl)
                    ++r.causes[el01 <= 0.0 ? 0 : (sky_el > el01 + 10.0 ? 1 : 2)];
                else
                    ++r.causes[sky_el < el01 - 10.0 ? 3 : 4];
            }
        }
        return r;
    };
    std::vector<StationResult> results(stations.size());
    {
        std::atomic<std::size_t> next{0};
        std::mutex error_mutex;
        std::exception_ptr error;
        auto worker = [&]() {
            std::vector<ut::predict::SkySat> sats;
            for (std::size_t i = next.fetch_add(1); i < stations.size(); i = next.fetch_add(1)) {
                try {
                    results[i] = compare_station(stations[i], &sats);
                } catch (...) {
                    std::lock_guard<std::mutex> lock(error_mutex);
                    if (!error) error = std::current_exception();
                    next.store(stations.size());
                }
            }
        };
        std::vector<std::thread> pool;
        for (int k = 1; k < threads; ++k) pool.emplace_back(worker);
        worker();
        for (auto &t : pool) t.join();
        if (error) std::rethrow_exception(error);
    }

    // Classes of station and of disagreement, as the comparison's table names them.
    Tally all, outside, near_node, mid_arc, inside;
    // Causes of disagreement, [0] mid-arc, [1] near a node.
    long open_side[2] = {}, taller_behind[2] = {}, missed_other[2] = {}, setback[2] = {}, false_other[2] = {};
    std::vector<double> horizon_diff;  // per station outside footprints
    std::ostringstream csv;
    csv << "arc_id,station,lat_deg,lon_deg,near_node,inside_building,samples,agreement,median_horizon_diff_deg\n";
    for (std::size_t i = 0; i < stations.size(); ++i) {
        const auto &st = stations[i];
        const StationResult &r = results[i];
        all.merge(r.t);
        if (r.inside) {
            inside.merge(r.t);
        } else {
            outside.merge(r.t);
            (r.near_node ? near_node : mid_arc).merge(r.t);
            horizon_diff.push_back(r.horizon_diff_deg);
            const int near = r.near_node ? 1 : 0;
            open_side[near] += r.causes[0], taller_behind[near] += r.causes[1], missed_other[near] += r.causes[2];
            setback[near] += r.causes[3], false_other[near] += r.causes[4];
        }
        char row[256];
        std::snprintf(row, sizeof row, "%lld,%d,%.7f,%.7f,%d,%d,%ld,%.4f,%.2f\n", static_cast<long long>(st.arc_id),
                      st.index, st.point.lat_deg, st.point.lon_deg, r.near_node ? 1 : 0, r.inside ? 1 : 0, r.t.total(),
                      r.t.agreement(), r.horizon_diff_deg);
        csv << row;
    }
    std::filesystem::create_directories(out_dir);
    ut_report::write_file_atomic(out_dir + "/skymask_city_stations.csv", csv.str());
    std::ostringstream md;
    md << "Trench vs skymask over " << stations.size() << " stations, " << sky.size() << " epochs (" << credit << ")\n\n"
       << kTallyHeader << tally_row("all", all) << tally_row("outside footprints", outside)
       << tally_row("mid-arc (>= 15 m from a node)", mid_arc)
       << tally_row("near a node (< 15 m)", near_node) << tally_row("inside a footprint (passage)", inside) << "\n";
    md << "| disagreement (stations outside footprints) | satellite-epochs | share of its kind | of them near a node | share of all mid-arc samples | share of all near-node samples |\n"
          "|---|---:|---:|---:|---:|---:|\n";
    auto share = [](long a, long n) { return pct(n ? double(a) / double(n) : NAN); };
    const long missed = open_side[0] + open_side[1] + taller_behind[0] + taller_behind[1] + missed_other[0] + missed_other[1];
    const long false_nlos = setback[0] + setback[1] + false_other[0] + false_other[1];
    auto cause = [&](const char *name, const long c[2], long kind) {
        md << "| " << name << " | " << c[0] + c[1] << " | " << share(c[0] + c[1], kind) << " | " << share(c[1], c[0] + c[1])
           << " | " << share(c[0], mid_arc.total()) << " | " << share(c[1], near_node.total()) << " |\n";
    };
    cause("trench LOS, skymask NLOS: the trench has no facade on that side (gap, square, open side)", open_side, missed);
    cause("trench LOS, skymask NLOS: a building over 10 deg above the trench's facade (taller one behind, tower)", taller_behind, missed);
    cause("trench LOS, skymask NLOS: within 10 deg of the facade (height or width off)", missed_other, missed);
    cause("trench NLOS, skymask LOS: the real edge over 10 deg below the trench's (set-back facade, gap, square)", setback, false_nlos);
    cause("trench NLOS, skymask LOS: within 10 deg", false_other, false_nlos);
    md << "\n";
    md << "Median over stations of the median |trench el01 - skymask edge| over the 360 azimuth bins: "
       << median_of(horizon_diff) << " deg\n";
    for (const auto &w : warnings) md << "warning " << w.second << " " << w.first << "\n";
    ut_report::write_file_atomic(out_dir + "/skymask_city.md", md.str());
    std::cout << md.str();
    return 0;
}

// ---------------------------------------------------------------------------------------
struct Meas {
    double t_s;
    double pr_m;
    Eigen::Vector3d sat;
    int system;  // libRSF: 1 GPS, 4 GLONASS, 8 Galileo, 32 BeiDou
    int id;
    double cn0;
};

struct GroupStats {
    std::vector<double> abs_err, cn0;
    void add(double e, double c) { abs_err.push_back(std::fabs(e)), cn0.push_back(c); }
    std::string row(const std::string &name) const {
        long over10 = 0;
        for (double e : abs_err) over10 += e > 10.0;
        std::ostringstream o;
        char b[160];
        std::snprintf(b, sizeof b, "| %s | %zu | %.1f | %s | %.1f |\n", name.c_str(), abs_err.size(), median_of(abs_err),
                      pct(abs_err.empty() ? NAN : double(over10) / double(abs_err.size())).c_str(), median_of(cn0));
        return b;
    }
};

int run_drive(const std::string &map_path, const Buildings &b, const std::string &input_path, const std::string &gt_path,
              const std::string &labels_path, const std::vector<std::string> &nav_paths, double antenna_m, double mask_deg,
              double radius_m, const std::string &out_dir, const std::string &credit) {
    // Ground truth by time stamp.
    std::map<long, Eigen::Vector3d> gt;
    {
        std::ifstream in(gt_path);
        if (!in) throw std::runtime_error("cannot read " + gt_path);
        std::string tag;
        double t, x, y, z;
        std::string line;
        while (std::getline(in, line)) {
            std::istringstream ls(line);
            if (ls >> tag >> t >> x >> y >> z && tag == "point3") gt[std::lround(t * 1000.0)] = {x, y, z};
        }
    }
    if (gt.size() < 2) throw std::runtime_error(gt_path + ": no point3 rows");
    std::vector<Meas> meas;
    {
        std::ifstream in(input_path);
        if (!in) throw std::runtime_error("cannot read " + input_path);
        std::string line, tag;
        while (std::getline(in, line)) {
            std::istringstream ls(line);
            Meas m;
            double cov, el;
            if (ls >> tag >> m.t_s >> m.pr_m >> cov >> m.sat.x() >> m.sat.y() >> m.sat.z() >> m.id >> m.system >> el >> m.cn0 &&
                tag == "pseudorange3")
                meas.push_back(m);
        }
    }
    ut_map *map = nullptr;
    if (ut_map_open(map_path.c_str(), &map) != UT_OK) throw std::runtime_error("cannot open " + map_path);

    // The street and the skymask at a true position (heading from the truth's motion).
    struct Site {
        bool ok = false;
        ut::predict::StationStreet street;
        ut::sim::Skymask mask;
        double lat = 0, lon = 0, h = 0;
    };
    auto ecef_to_geodetic = [](const Eigen::Vector3d &r, double *lat, double *lon, double *h) {
        const double a = 6378137.0, f = 1.0 / 298.257223563, e2 = f * (2 - f);
        *lon = std::atan2(r.y(), r.x());
        const double p = std::hypot(r.x(), r.y());
        double la = std::atan2(r.z(), p * (1 - e2));
        for (int i = 0; i < 6; ++i) {
            const double n = a / std::sqrt(1 - e2 * std::sin(la) * std::sin(la));
            *h = p / std::cos(la) - n;
            la = std::atan2(r.z(), p * (1 - e2 * n / (n + *h)));
        }
        *lat = la / kRadPerDeg, *lon /= kRadPerDeg;
    };
    std::map<long, Site> sites;
    long unmatched = 0;
    auto site_at = [&](long key) -> const Site & {
        auto it = sites.find(key);
        if (it != sites.end()) return it->second;
        Site s;
        auto g = gt.find(key);
        if (g != gt.end()) {
            ecef_to_geodetic(g->second, &s.lat, &s.lon, &s.h);
            double heading = NAN;
            auto nx = std::next(g);
            if (nx != gt.end() && (nx->second - g->second).norm() > 0.5) {
                const ut::predict::LocalFrame f(s.lat, s.lon, s.h);
                const Eigen::Vector3d d = f.ecef_to_enu * (nx->second - g->second);
                heading = std::fmod(std::atan2(d.x(), d.y()) / kRadPerDeg + 360.0, 360.0);
            }
            ut_match m;
            if (ut_map_match(map, s.lat, s.lon, heading, 30.0, &m) == UT_OK) {
                s.street.trench = m.trench;
                s.street.street_azimuth_deg = m.street_azimuth_deg;
                s.street.lateral_offset_m = std::clamp(m.lateral_offset_m, -m.trench.w_right_m + 0.1, m.trench.w_left_m - 0.1);
                const ut::extract::XY xy = b.data.frame.from_lonlat(s.lon, s.lat);
                s.mask = ut::sim::compute_skymask(b.scene, Eigen::Vector3d(xy.x_m, xy.y_m, antenna_m), radius_m);
                s.ok = true;
            } else {
                ++unmatched;
            }
        }
        return sites.emplace(key, s).first->second;
    };
    auto azel = [](const Site &s, const Eigen::Vector3d &sat, double *az, double *el) {
        const ut::predict::LocalFrame f(s.lat, s.lon, s.h);
        const Eigen::Vector3d d = f.ecef_to_enu * (sat - f.origin_ecef_m);
        *el = std::asin(d.z() / d.norm()) / kRadPerDeg;
        *az = std::fmod(std::atan2(d.x(), d.y()) / kRadPerDeg + 360.0, 360.0);
    };

    // Real range errors as docs/calibration.md defines them (tools/evidence-fit): the
    // pseudorange less the range from the truth with the Earth's rotation during the
    // flight, less the epoch's clock per system taken as the consensus (the value with the
    // most satellites within 5 m, refined as their mean; NLOS errors are one-sided, so a
    // median would carry them into the clock).
    std::map<std::pair<long, int>, std::vector<double>> resid;
    for (const auto &m : meas) {
        const long key = std::lround(m.t_s * 1000.0);
        auto g = gt.find(key);
        if (g == gt.end()) continue;
        resid[{key, m.system}].push_back(m.pr_m - geometric_range_m(m.sat, g->second));
    }
    std::map<std::pair<long, int>, double> clock;
    for (const auto &r : resid) {
        double c = 0.0;
        if (consensus_clock(r.second, &c)) clock[r.first] = c;
    }
    GroupStats t_los, t_nlos, s_los, s_nlos, both_los, both_nlos;
    Tally drive_tally;
    long confusion[2][2][2] = {};  // [model][predicted NLOS][real |error| > 10 m]
    long used = 0, no_clock = 0;
    for (const auto &m : meas) {
        const long key = std::lround(m.t_s * 1000.0);
        auto c = clock.find({key, m.system});
        if (c == clock.end()) {
            ++no_clock;
            continue;
        }
        const Site &s = site_at(key);
        if (!s.ok || s.mask.inside_building) continue;
        double az, el;
        azel(s, m.sat, &az, &el);
        if (el < mask_deg) continue;
        const double err = m.pr_m - geometric_range_m(m.sat, gt[key]) - c->second;
        const bool tl = trench_los(s.street, antenna_m, az, el, nullptr);
        const bool sl = ut::sim::skymask_los(s.mask, az, el);
        (tl ? t_los : t_nlos).add(err, m.cn0);
        (sl ? s_los : s_nlos).add(err, m.cn0);
        if (tl == sl) (tl ? both_los : both_nlos).add(err, m.cn0);
        drive_tally.add(tl, sl);
        const int real_bad = std::fabs(err) > kRealNlos_m;
        ++confusion[0][tl ? 0 : 1][real_bad];
        ++confusion[1][sl ? 0 : 1][real_bad];
        ++used;
    }
    std::ostringstream md;
    md << "Real drive: " << used << " measurements above " << mask_deg << " deg at the true positions (" << credit << ")\n\n"
       << kTallyHeader << tally_row("drive", drive_tally) << "\n"
       << "| predicted | measurements | median abs range error (m) | share over 10 m | median C/N0 (dB-Hz) |\n"
       << "|---|---:|---:|---:|---:|\n"
       << t_los.row("trench LOS") << t_nlos.row("trench NLOS") << s_los.row("skymask LOS") << s_nlos.row("skymask NLOS")
       << both_los.row("both LOS") << both_nlos.row("both NLOS") << "\n";
    md << "Against the real range error (|error| > 10 m taken as NLOS):\n\n";
    confusion_table(md, confusion, "error <= 10 m", "error > 10 m");
    if (no_clock) md << "\n" << no_clock << " measurements without a consensus clock (fewer than 2 of their system within 5 m), not used\n";
    md << "\n";

    if (!labels_path.empty()) {
        ut::gnss::EphemerisStore store;
        for (const auto &p : nav_paths) store.add(ut::gnss::read_rinex_nav(p));
        std::ifstream in(labels_path);
        if (!in) throw std::runtime_error("cannot read " + labels_path);
        std::string line;
        std::getline(in, line);
        long conf[2][2][2] = {};  // [model][predicted nlos][label nlos]
        long skipped = 0, labelled = 0;
        std::vector<double> cn0_label[2];
        while (std::getline(in, line)) {
            std::vector<std::string> f;
            std::stringstream ss(line);
            std::string item;
            while (std::getline(ss, item, ';')) f.push_back(item);
            if (f.size() < 34 || (f[33] != "0" && f[33] != "1")) {
                ++skipped;
                continue;
            }
            const int label_nlos = f[33] == "1";
            ut::gnss::GpsTime t;
            t.week = std::stoi(f[0]);
            t.tow_s = std::stod(f[1]);
            const double lon = std::stod(f[2]), lat = std::stod(f[4]), h = std::stod(f[6]);
            ut::gnss::SatId sat;
            sat.system = f[24] == "GPS" ? ut::gnss::System::Gps : f[24] == "Glonass" ? ut::gnss::System::Glonass : ut::gnss::System::Sbas;
            sat.prn = std::stoi(f[25]);
            ut::gnss::SatState state;
            if (sat.system == ut::gnss::System::Sbas || store.satellite_state(sat, t, &state) != ut::gnss::EphemerisStatus::Ok) {
                ++skipped;
                continue;
            }
            // Heading: 0 = east, counter-clockwise, radians.
            const double heading = std::fmod(90.0 - std::stod(f[8]) / kRadPerDeg + 720.0, 360.0);
            Site s;
            s.lat = lat, s.lon = lon, s.h = h;
            ut_match m;
            if (ut_map_match(map, lat, lon, heading, 30.0, &m) != UT_OK) {
                ++skipped;
                continue;
            }
            s.street.trench = m.trench;
            s.street.street_azimuth_deg = m.street_azimuth_deg;
            s.street.lateral_offset_m = std::clamp(m.lateral_offset_m, -m.trench.w_right_m + 0.1, m.trench.w_left_m - 0.1);
            const ut::extract::XY xy = b.data.frame.from_lonlat(lon, lat);
            s.mask = ut::sim::compute_skymask(b.scene, Eigen::Vector3d(xy.x_m, xy.y_m, antenna_m), radius_m);
            double az, el;
            azel(s, state.pos_ecef_m, &az, &el);
            if (el < 0.0) {
                ++skipped;
                continue;
            }
            const bool tl = trench_los(s.street, antenna_m, az, el, nullptr);
            const bool sl = ut::sim::skymask_los(s.mask, az, el);
            ++conf[0][tl ? 0 : 1][label_nlos];
            ++conf[1][sl ? 0 : 1][label_nlos];
            cn0_label[label_nlos].push_back(std::stod(f[28]));
            ++labelled;
        }
        md << "Labelled satellites (first 31 epochs, " << labelled << " labels used, " << skipped << " without a label, ephemeris or match):\n\n";
        confusion_table(md, conf, "label LOS", "label NLOS");
        md << "\nMedian C/N0 of the labelled LOS: " << median_of(cn0_label[0]) << " dB-Hz, NLOS: " << median_of(cn0_label[1])
           << " dB-Hz\n";
    }
    if (unmatched) md << "warning " << unmatched << " true positions with no arc within 30 m\n";
    ut_map_close(map);
    std::filesystem::create_directories(out_dir);
    ut_report::write_file_atomic(out_dir + "/skymask_drive.md", md.str());
    std::cout << md.str();
    return 0;
}

int run(int argc, char **argv) {
    std::string map_path, out_dir, start_text, input_path, gt_path, labels_path;
    std::string credit;
    std::vector<std::string> nav_paths;
    bool city = false, drive = false, walker = false;
    double duration_h = 24.0, step_s = 300.0, antenna_m = 1.5, mask_deg = NAN, radius_m = 500.0, spacing_m = 0.0;
    int threads = 2;
    std::string systems = "GREC";
    ut::extract::LayerOptions layers;
    ut::cli::Args args(argc, argv);
    while (args.next()) {
        if (args.is("--map")) map_path = args.value();
        else if (args.is("-o")) out_dir = args.value();
        else if (args.is("--osm")) layers.osm_path = args.value();
        else if (args.is("--buildings")) ut::extract::split_path_layer(args.value(), layers.buildings_path, layers.buildings_layer);
        else if (args.is("--roads")) ut::extract::split_path_layer(args.value(), layers.roads_path, layers.roads_layer);
        else if (args.is("--height-field")) layers.height_field = args.value();
        else if (args.is("--city")) city = true;
        else if (args.is("--drive")) drive = true;
        else if (args.is("--nav")) nav_paths.push_back(args.value());
        else if (args.is("--walker")) walker = true;
        else if (args.is("--start")) start_text = args.value();
        else if (args.is("--duration-h")) duration_h = args.number();
        else if (args.is("--step-s")) step_s = args.number();
        else if (args.is("--systems")) systems = args.value();
        else if (args.is("--spacing-m")) spacing_m = args.number();
        else if (args.is("--input")) input_path = args.value();
        else if (args.is("--gt")) gt_path = args.value();
        else if (args.is("--labels")) labels_path = args.value();
        else if (args.is("--antenna-height-m")) antenna_m = args.number();
        else if (args.is("--mask-deg")) mask_deg = args.number();
        else if (args.is("--radius-m")) radius_m = args.number();
        else if (args.is("--credit")) credit = args.value();
        else if (args.is("--threads")) threads = static_cast<int>(args.integer_in(1, 256));
        else if (args.is("-h") || args.is("--help")) {
            std::cout << kUsage;
            return 0;
        } else
            args.unknown();
    }
    if (map_path.empty() || out_dir.empty()) throw UsageError{"--map and -o are required"};
    if (city == drive) throw UsageError{"give --city or --drive"};
    if (layers.osm_path.empty() && layers.buildings_path.empty()) throw UsageError{"--osm or --buildings is required"};
    if (!(step_s > 0) || !(duration_h > 0) || !(radius_m > 0)) throw UsageError{"--step-s, --duration-h and --radius-m must be > 0"};
    if (!(antenna_m >= 0 && antenna_m <= 10)) throw UsageError{"--antenna-height-m must be in [0, 10]"};
    if (std::isnan(mask_deg)) mask_deg = city ? 5.0 : 10.0;
    if (credit.empty())
        credit = city ? "map data (c) OpenStreetMap contributors, ODbL"
                      : "map data (c) OpenStreetMap contributors, ODbL; drive: smartLoc, TU Chemnitz, CC BY-SA 4.0";
    const Buildings b = load_buildings(layers);
    std::cerr << "utrench-skymask: " << b.data.buildings.size() << " buildings, " << b.scene.facades().size() << " walls\n";
    if (drive) {
        if (input_path.empty() || gt_path.empty()) throw UsageError{"--drive needs --input and --gt"};
        if (!labels_path.empty() && nav_paths.empty()) throw UsageError{"--labels needs --nav files for the satellites"};
        return run_drive(map_path, b, input_path, gt_path, labels_path, nav_paths, antenna_m, mask_deg, radius_m, out_dir,
                         credit);
    }
    if (walker == !nav_paths.empty()) throw UsageError{"--city needs --nav files or --walker"};
    ut::gnss::GpsTime start;
    std::vector<ut::predict::SkyEpoch> sky;
    if (!start_text.empty()) {
        int y, mo, d, h, mi;
        double s;
        if (std::sscanf(start_text.c_str(), "%d-%d-%d %d:%d:%lf", &y, &mo, &d, &h, &mi, &s) != 6)
            throw UsageError{"--start needs 'YYYY-MM-DD hh:mm:ss'"};
        start = ut::gnss::GpsTime::from_calendar(y, mo, d, h, mi, s);
    } else {
        start = ut::gnss::GpsTime::from_calendar(2016, 6, 6, 0, 0, 0);
    }
    if (walker) {
        sky = ut::predict::sky_walker(start, duration_h * 3600.0, step_s);
    } else {
        ut::gnss::EphemerisStore store;
        for (const auto &p : nav_paths) store.add(ut::gnss::read_rinex_nav(p));
        std::vector<ut::gnss::System> sys;
        for (const char c : systems)
            if (const auto s = ut::gnss::system_from_letter(c)) sys.push_back(*s);
        long missing = 0;
        sky = ut::predict::sky_from_nav(store, sys, start, duration_h * 3600.0, step_s, &missing);
    }
    return run_city(map_path, b, sky, antenna_m, mask_deg, radius_m, spacing_m, threads, out_dir, credit);
}

}  // namespace

int main(int argc, char **argv) {
    return ut::cli::guarded_main("utrench-skymask", kUsage, 2, argc, argv, run);
}
