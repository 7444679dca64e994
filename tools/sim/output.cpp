#include "output.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include <unistd.h>

#include "core/geodesy.hpp"

namespace ut::sim {

namespace {

std::string fmt(const char *f, ...) __attribute__((format(printf, 1, 2)));
std::string fmt(const char *f, ...) {
    char buf[512];
    va_list ap;
    va_start(ap, f);
    std::vsnprintf(buf, sizeof buf, f, ap);
    va_end(ap);
    return buf;
}

// A RINEX header line: 60 columns of content, then the label.
std::string header_line(const std::string &content, const std::string &label) {
    std::string c = content.substr(0, 60);
    c.resize(60, ' ');
    return c + label + "\n";
}

double median(std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    const size_t m = v.size() / 2;
    return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

const char *obs_code(ut::gnss::System s) {
    return s == ut::gnss::System::Beidou ? "C2I" : "C1C";
}
const char *snr_code(ut::gnss::System s) {
    return s == ut::gnss::System::Beidou ? "S2I" : "S1C";
}

std::string json_string(const std::string &s) {
    std::string o = "\"";
    for (char c : s) {
        if (c == '"' || c == '\\') o += '\\';
        if (static_cast<unsigned char>(c) >= 0x20) o += c;
    }
    return o + "\"";
}

std::string num(double v, int decimals) {
    if (!std::isfinite(v)) return "";
    return fmt("%.*f", decimals, v);
}

}  // namespace

void write_file_atomic(const std::string &path, const std::string &content) {
    const std::string tmp = path + ".tmp." + std::to_string(::getpid());
    {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        if (!out) throw std::runtime_error("cannot write '" + tmp + "'");
        out << content;
        out.flush();
        if (!out) {
            std::remove(tmp.c_str());
            throw std::runtime_error("cannot write '" + tmp + "' (disk full?)");
        }
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
        std::remove(tmp.c_str());
        throw std::runtime_error("cannot rename '" + tmp + "' to '" + path + "'");
    }
}

void gps_to_calendar(const ut::gnss::GpsTime &t0, int *year, int *month, int *day, int *hour, int *minute,
                     double *second) {
    const ut::gnss::GpsTime t = t0.normalised();
    // Round to the microsecond first so 41.9999999 does not print as 60 seconds.
    const double tow = std::round(t.tow_s * 1e6) / 1e6;
    long days = t.week * 7L + static_cast<long>(std::floor(tow / 86400.0));
    double sod = tow - std::floor(tow / 86400.0) * 86400.0;
    // Days from 1980-01-06 to a civil date (Howard Hinnant's algorithm from 1970-01-01).
    long z = days + 3657 + 719468;  // 1970-01-01 -> 1980-01-06 is 3657 days
    const long era = (z >= 0 ? z : z - 146096) / 146097;
    const long doe = z - era * 146097;
    const long yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
    long y = yoe + era * 400;
    const long doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    const long mp = (5 * doy + 2) / 153;
    const long d = doy - (153 * mp + 2) / 5 + 1;
    const long m = mp < 10 ? mp + 3 : mp - 9;
    y += m <= 2;
    *year = static_cast<int>(y);
    *month = static_cast<int>(m);
    *day = static_cast<int>(d);
    *hour = static_cast<int>(sod / 3600.0);
    sod -= *hour * 3600.0;
    *minute = static_cast<int>(sod / 60.0);
    *second = sod - *minute * 60.0;
}

std::string rinex_obs_text(const SimResult &r, const SimConfig &cfg) {
    std::set<ut::gnss::System> systems;
    for (const auto &e : r.epochs)
        for (const auto &s : e.sats)
            if (s.tracked) systems.insert(s.sat.system);
    if (systems.empty()) systems.insert(ut::gnss::System::Gps);
    std::string h;
    const char file_sys = systems.size() == 1 ? ut::gnss::system_letter(*systems.begin()) : 'M';
    h += header_line(fmt("%9.2f%11s%-20s%c%19s", 3.03, "", "OBSERVATION DATA", file_sys, ""),
                     "RINEX VERSION / TYPE");
    int y = 1980, mo = 1, d = 6, hh = 0, mi = 0;
    double sec = 0;
    if (!r.epochs.empty()) gps_to_calendar(r.epochs.front().time, &y, &mo, &d, &hh, &mi, &sec);
    // The creation date is the simulated start, so that one seed gives one file.
    h += header_line(fmt("%-20s%-20s%04d%02d%02d %02d%02d%02d GPS", "utrench-sim", "UrbanTrench", y, mo, d,
                         hh, mi, static_cast<int>(sec)),
                     "PGM / RUN BY / DATE");
    h += header_line(fmt("simulated: seed %llu, receiver %s", static_cast<unsigned long long>(cfg.seed),
                         cfg.receiver.name.c_str()),
                     "COMMENT");
    h += header_line("UTRENCH-SIM", "MARKER NAME");
    h += header_line("NON_GEODETIC", "MARKER TYPE");
    h += header_line(fmt("%-20s%-40s", "simulator", "UrbanTrench"), "OBSERVER / AGENCY");
    h += header_line(fmt("%-20s%-20s%-20s", "0", cfg.receiver.name.c_str(), "utrench-sim"),
                     "REC # / TYPE / VERS");
    h += header_line(fmt("%-20s%-20s", "0", "SIMULATED"), "ANT # / TYPE");
    Eigen::Vector3d approx = Eigen::Vector3d::Zero();
    if (!r.epochs.empty()) {
        const auto &e = r.epochs.front();
        approx = ut::geodetic_to_ecef({e.lat_deg * 3.14159265358979323846 / 180.0,
                                       e.lon_deg * 3.14159265358979323846 / 180.0, e.height_m});
    }
    h += header_line(fmt("%14.4f%14.4f%14.4f", approx.x(), approx.y(), approx.z()), "APPROX POSITION XYZ");
    h += header_line(fmt("%14.4f%14.4f%14.4f", 0.0, 0.0, 0.0), "ANTENNA: DELTA H/E/N");
    for (auto s : systems)
        h += header_line(fmt("%c  %3d %s %s", ut::gnss::system_letter(s), 2, obs_code(s), snr_code(s)),
                         "SYS / # / OBS TYPES");
    h += header_line("DBHZ", "SIGNAL STRENGTH UNIT");
    h += header_line(fmt("%10.3f", 1.0 / cfg.rate_hz), "INTERVAL");
    h += header_line(fmt("  %04d    %02d    %02d    %02d    %02d   %10.7f     GPS", y, mo, d, hh, mi, sec),
                     "TIME OF FIRST OBS");
    if (systems.count(ut::gnss::System::Glonass)) {
        std::string line = fmt("%3zu ", r.glonass_channels.size());
        size_t on_line = 0;
        for (const auto &c : r.glonass_channels) {
            if (on_line == 8) {
                h += header_line(line, "GLONASS SLOT / FRQ #");
                line = "    ";
                on_line = 0;
            }
            line += fmt("R%02d %2d ", c.first, c.second);
            ++on_line;
        }
        h += header_line(line, "GLONASS SLOT / FRQ #");
        h += header_line(" C1C    0.000 C1P    0.000 C2C    0.000 C2P    0.000", "GLONASS COD/PHS/BIS");
    }
    h += header_line("", "END OF HEADER");

    std::string body;
    body.reserve(r.epochs.size() * 40 * 30);
    for (const auto &e : r.epochs) {
        int n = 0;
        for (const auto &s : e.sats) n += s.tracked;
        gps_to_calendar(e.time, &y, &mo, &d, &hh, &mi, &sec);
        body += fmt("> %04d %02d %02d %02d %02d%11.7f  0%3d\n", y, mo, d, hh, mi, sec, n);
        std::vector<const SatEpoch *> sorted;
        for (const auto &s : e.sats)
            if (s.tracked) sorted.push_back(&s);
        std::sort(sorted.begin(), sorted.end(),
                  [](const SatEpoch *a, const SatEpoch *b) { return a->sat < b->sat; });
        for (const SatEpoch *s : sorted)
            body += fmt("%s%14.3f  %14.3f  \n", s->sat.str().c_str(), s->pseudorange_m, s->cn0_dbhz);
    }
    return h + body;
}

std::string truth_csv_text(const SimResult &r) {
    std::string out =
        "gps_week,tow_s,lat_deg,lon_deg,height_m,lateral_offset_m,arc_id,heading_deg,speed_m_s\n";
    for (const auto &e : r.epochs) {
        double heading = std::fmod(e.vehicle.heading_deg - e.grid_north_deg + 720.0, 360.0);
        out += fmt("%d,%.3f,%.9f,%.9f,%.3f,%.3f,%lld,%.2f,%.3f\n", e.time.week, e.time.tow_s, e.lat_deg,
                   e.lon_deg, e.height_m, e.vehicle.lateral_offset_m,
                   static_cast<long long>(e.vehicle.arc_id), heading, e.vehicle.speed_m_s);
    }
    return out;
}

std::string sat_truth_csv_text(const SimResult &r) {
    std::string out = "gps_week,tow_s,sat,az_deg,el_deg,truth_path,extra_path_m,cn0_dbhz,tracked,error_m,diffuse,path_cn0_dbhz\n";
    for (const auto &e : r.epochs)
        for (const auto &s : e.sats) {
            const bool has_path = s.path != TruthPath::blocked;
            out += fmt("%d,%.3f,%s,%.3f,%.3f,%s,%s,%s,%d,%s,%d,%s\n", e.time.week, e.time.tow_s,
                       s.sat.str().c_str(), s.az_deg, s.el_deg, truth_path_name(s.path),
                       has_path ? num(s.extra_path_m, 3).c_str() : "",
                       has_path ? num(s.cn0_dbhz, 1).c_str() : "", s.tracked ? 1 : 0,
                       s.tracked ? num(s.error_m, 3).c_str() : "", s.diffuse ? 1 : 0,
                       has_path ? num(s.path_cn0_dbhz, 1).c_str() : "");
        }
    return out;
}

SimStats compute_stats(const SimResult &r) {
    SimStats st;
    st.epochs = static_cast<long>(r.epochs.size());
    long los = 0, nlos = 0, diff = 0, blocked = 0, t_los = 0, t_nlos = 0, t_diff = 0, t_scat = 0;
    std::vector<double> per_epoch, over10_epoch, abs_err;
    st.bands = {{"<25", -1e9, 25, 0, 0, 0},
                {"25-32", 25, 32, 0, 0, 0},
                {"32-38", 32, 38, 0, 0, 0},
                {"38-44", 38, 44, 0, 0, 0},
                {">=44", 44, 1e9, 0, 0, 0}};
    std::vector<std::vector<double>> band_err(st.bands.size());
    long o10 = 0, o30 = 0, o100 = 0;
    for (const auto &e : r.epochs) {
        int tracked = 0, over10 = 0;
        for (const auto &s : e.sats) {
            ++st.observations;
            switch (s.path) {
                case TruthPath::los:
                    ++los;
                    break;
                case TruthPath::diffracted:
                    ++diff;
                    break;
                case TruthPath::blocked:
                    ++blocked;
                    break;
                default:
                    ++nlos;
                    break;
            }
            if (!s.tracked) continue;
            ++tracked;
            t_scat += s.diffuse;
            if (s.path == TruthPath::los)
                ++t_los;
            else if (s.path == TruthPath::diffracted)
                ++t_diff;
            else
                ++t_nlos;
            const double a = std::abs(s.error_m);
            abs_err.push_back(a);
            o10 += a > 10;
            o30 += a > 30;
            o100 += a > 100;
            over10 += a > 10;
            for (size_t b = 0; b < st.bands.size(); ++b)
                if (s.cn0_dbhz >= st.bands[b].lo_dbhz && s.cn0_dbhz < st.bands[b].hi_dbhz)
                    band_err[b].push_back(a);
        }
        per_epoch.push_back(tracked);
        over10_epoch.push_back(over10);
    }
    const double obs = static_cast<double>(std::max<long>(1, st.observations));
    st.share_los = static_cast<double>(los) / obs;
    st.share_nlos = static_cast<double>(nlos) / obs;
    st.share_diffracted = static_cast<double>(diff) / obs;
    st.share_blocked = static_cast<double>(blocked) / obs;
    st.tracked = static_cast<long>(abs_err.size());
    const double tr = static_cast<double>(std::max<long>(1, st.tracked));
    st.tracked_share_los = static_cast<double>(t_los) / tr;
    st.tracked_share_nlos = static_cast<double>(t_nlos) / tr;
    st.tracked_share_diffracted = static_cast<double>(t_diff) / tr;
    st.tracked_share_scattered = static_cast<double>(t_scat) / tr;
    st.share_over_10 = static_cast<double>(o10) / tr;
    st.share_over_30 = static_cast<double>(o30) / tr;
    st.share_over_100 = static_cast<double>(o100) / tr;
    st.median_abs_m = median(abs_err);
    double sum = 0;
    for (double x : per_epoch) sum += x;
    st.tracked_per_epoch_mean = per_epoch.empty() ? 0 : sum / static_cast<double>(per_epoch.size());
    st.tracked_per_epoch_median = median(per_epoch);
    st.over10_per_epoch_median = median(over10_epoch);
    for (size_t b = 0; b < st.bands.size(); ++b) {
        st.bands[b].count = static_cast<long>(band_err[b].size());
        st.bands[b].median_abs_m = median(band_err[b]);
        long c = 0;
        for (double x : band_err[b]) c += x > 10;
        st.bands[b].share_over_10 =
            band_err[b].empty() ? 0 : static_cast<double>(c) / static_cast<double>(band_err[b].size());
    }
    return st;
}

std::string summary_json_text(const SimResult &r, const SimConfig &cfg, const SimStats &s,
                              const std::string &inputs_json) {
    std::ostringstream o;
    o << "{\n";
    o << "  \"tool\": \"utrench-sim\",\n";
    o << "  \"inputs\": " << inputs_json << ",\n";
    o << "  \"seed\": " << cfg.seed << ",\n";
    o << "  \"receiver\": {\"preset\": \"" << cfg.receiver.name
      << "\", \"tracking_threshold_dbhz\": " << cfg.receiver.tracking_threshold_dbhz
      << ", \"bounce_loss_db\": "
      << (std::isfinite(cfg.receiver.bounce_loss_db) ? fmt("%g", cfg.receiver.bounce_loss_db) : std::string("null"))
      << ", \"facade_material\": \"" << cfg.trace.material.name << "\""
      << ", \"scatter_s\": " << (cfg.trace.scattering ? cfg.trace.scatter_s : 0.0)
      << ", \"elevation_mask_deg\": " << cfg.receiver.elevation_mask_deg << "},\n";
    o << "  \"rate_hz\": " << cfg.rate_hz << ",\n";
    o << "  \"epochs\": " << s.epochs << ",\n";
    if (!r.epochs.empty())
        o << "  \"start\": {\"gps_week\": " << r.epochs.front().time.week
          << ", \"tow_s\": " << fmt("%.3f", r.epochs.front().time.tow_s) << "},\n";
    o << "  \"observations_above_mask\": " << s.observations << ",\n";
    o << "  \"share_los\": " << fmt("%.4f", s.share_los) << ",\n";
    o << "  \"share_nlos\": " << fmt("%.4f", s.share_nlos) << ",\n";
    o << "  \"share_diffracted\": " << fmt("%.4f", s.share_diffracted) << ",\n";
    o << "  \"share_blocked\": " << fmt("%.4f", s.share_blocked) << ",\n";
    o << "  \"tracked_observations\": " << s.tracked << ",\n";
    o << "  \"tracked_share_los\": " << fmt("%.4f", s.tracked_share_los) << ",\n";
    o << "  \"tracked_share_nlos\": " << fmt("%.4f", s.tracked_share_nlos) << ",\n";
    o << "  \"tracked_share_diffracted\": " << fmt("%.4f", s.tracked_share_diffracted) << ",\n";
    o << "  \"tracked_share_diffuse_scattering\": " << fmt("%.4f", s.tracked_share_scattered) << ",\n";
    o << "  \"satellites_tracked_per_epoch\": {\"mean\": " << fmt("%.2f", s.tracked_per_epoch_mean)
      << ", \"median\": " << fmt("%.1f", s.tracked_per_epoch_median) << "},\n";
    o << "  \"error_distribution\": {\n";
    o << "    \"what\": \"|pseudorange - (range + clocks + modelled atmosphere)| of tracked signals: extra "
         "path + "
         "multipath + noise\",\n";
    o << "    \"median_abs_m\": " << fmt("%.2f", s.median_abs_m) << ",\n";
    o << "    \"share_over_10_m\": " << fmt("%.4f", s.share_over_10) << ",\n";
    o << "    \"share_over_30_m\": " << fmt("%.4f", s.share_over_30) << ",\n";
    o << "    \"share_over_100_m\": " << fmt("%.4f", s.share_over_100) << ",\n";
    o << "    \"satellites_over_10_m_per_epoch_median\": " << fmt("%.1f", s.over10_per_epoch_median) << ",\n";
    o << "    \"by_cn0\": [";
    for (size_t b = 0; b < s.bands.size(); ++b)
        o << (b ? ", " : "") << "{\"band_dbhz\": \"" << s.bands[b].name
          << "\", \"count\": " << s.bands[b].count
          << ", \"median_abs_m\": " << fmt("%.2f", s.bands[b].median_abs_m)
          << ", \"share_over_10_m\": " << fmt("%.4f", s.bands[b].share_over_10) << "}";
    o << "],\n";
    o << "    \"real_berlin_drive\": {\"share_over_10_m\": 0.43, \"share_over_30_m\": 0.26, "
         "\"share_over_100_m\": 0.05, "
         "\"satellites_over_10_m_per_epoch_median\": 6, \"median_abs_m_by_cn0\": {\"38-44\": 2.7, \"32-38\": "
         "20, "
         "\"25-32\": 41, \"<25\": 90}}\n";
    o << "  },\n";
    o << "  \"ray_trace_seconds\": " << fmt("%.2f", r.ray_time_s) << ",\n";
    o << "  \"warnings\": {";
    bool first = true;
    for (const auto &w : r.warnings) {
        o << (first ? "" : ", ") << json_string(w.first) << ": " << w.second;
        first = false;
    }
    o << "}\n}\n";
    return o.str();
}

}  // namespace ut::sim
