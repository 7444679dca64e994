#include "rtklib_pos.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "core/geodesy.hpp"
#include "table_io.hpp"

namespace ut_report {

namespace {

using ut::gnss::GpsTime;

constexpr double kPi = 3.14159265358979323846;

bool to_double(const std::string &s, double *out) {
    char *end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (end == s.c_str() || *end != '\0' || !std::isfinite(v)) return false;
    *out = v;
    return true;
}

bool to_int(const std::string &s, int *out) {
    char *end = nullptr;
    const long v = std::strtol(s.c_str(), &end, 10);
    if (end == s.c_str() || *end != '\0' || v < -1000000 || v > 1000000) return false;
    *out = static_cast<int>(v);
    return true;
}

std::vector<std::string> tokens(const std::string &line) {
    std::istringstream ss(line);
    std::vector<std::string> t;
    std::string w;
    while (ss >> w) t.push_back(w);
    return t;
}

// "2016/06/06" + "11:10:41.700" -> calendar fields; false when malformed.
bool parse_calendar(const std::string &date, const std::string &clock, int f[5], double *sec) {
    if (std::sscanf(date.c_str(), "%d/%d/%d", &f[0], &f[1], &f[2]) != 3) return false;
    const std::size_t c1 = clock.find(':'), c2 = clock.rfind(':');
    if (c1 == std::string::npos || c2 == c1) return false;
    if (!to_int(clock.substr(0, c1), &f[3]) || !to_int(clock.substr(c1 + 1, c2 - c1 - 1), &f[4]) ||
        !to_double(clock.substr(c2 + 1), sec))
        return false;
    return f[0] >= 1980 && f[1] >= 1 && f[1] <= 12 && f[2] >= 1 && f[2] <= 31 && f[3] >= 0 && f[3] <= 24 &&
           f[4] >= 0 && f[4] < 60 && *sec >= 0.0 && *sec < 61.0;
}

// A time in the file's time system -> GPST. UTC and JST (UTC + 9 h) use the leap-second table.
bool parse_time(const std::string &a, const std::string &b, PosFile::TimeSystem ts, GpsTime *out) {
    GpsTime t;
    if (a.find('/') != std::string::npos) {
        int f[5];
        double sec = 0.0;
        if (!parse_calendar(a, b, f, &sec)) return false;
        if (ts == PosFile::TimeSystem::kGpst) {
            t = GpsTime::from_calendar(f[0], f[1], f[2], f[3], f[4], sec);
        } else {
            // gps_from_utc wants the UTC calendar: JST minus 9 h, via the GPST-scale
            // calendar arithmetic (leap seconds do not matter for a fixed offset).
            const double shift_s = ts == PosFile::TimeSystem::kJst ? -9.0 * 3600.0 : 0.0;
            const GpsTime naive =
                GpsTime::from_calendar(f[0], f[1], f[2], f[3], f[4], sec).plus_seconds(shift_s);
            t = naive.plus_seconds(ut::gnss::gps_minus_utc_s(naive));
        }
    } else {
        int week = 0;
        double tow = 0.0;
        if (!to_int(a, &week) || !to_double(b, &tow) || week < 0 || tow < 0.0 ||
            tow >= ut::gnss::kSecondsPerWeek)
            return false;
        t.week = week;
        t.tow_s = tow;
        if (ts == PosFile::TimeSystem::kJst) t = t.plus_seconds(-9.0 * 3600.0);
        if (ts != PosFile::TimeSystem::kGpst) t = t.plus_seconds(ut::gnss::gps_minus_utc_s(t));
    }
    *out = t.normalised();
    return true;
}

void read_header(const std::string &line, PosFile *pos) {
    if (line.find("obs start") != std::string::npos) {
        const std::size_t w = line.find("(week");
        int week = 0;
        double tow = 0.0;
        if (w != std::string::npos && std::sscanf(line.c_str() + w, "(week%d %lfs)", &week, &tow) == 2) {
            GpsTime t;
            t.week = week;
            t.tow_s = tow;
            pos->obs_start = t.normalised();
        }
        return;
    }
    // The column header: "%  GPST   x-ecef(m) ..." or "%  UTC   latitude(deg) ...".
    if (line.find("e-baseline") != std::string::npos || line.find("e-ecef") != std::string::npos)
        throw std::runtime_error(
            "ENU baseline solutions (out-solformat=enu) are not supported; use xyz or llh");
    const bool ecef = line.find("x-ecef") != std::string::npos;
    const bool llh = line.find("latitude") != std::string::npos;
    if (!ecef && !llh) return;
    pos->coordinates = ecef                                              ? PosFile::Coordinates::kEcef
                       : line.find("latitude(deg)") != std::string::npos ? PosFile::Coordinates::kLlhDeg
                                                                         : PosFile::Coordinates::kLlhDms;
    const std::vector<std::string> t = tokens(line.substr(1));
    const std::string ts = t.empty() ? "" : t[0];
    if (ts == "UTC")
        pos->time_system = PosFile::TimeSystem::kUtc;
    else if (ts == "JST")
        pos->time_system = PosFile::TimeSystem::kJst;
    else
        pos->time_system = PosFile::TimeSystem::kGpst;
}

// d m s (RTKLIB writes the sign on the degrees, "-0" included) -> degrees.
bool dms_to_deg(const std::string &d, const std::string &m, const std::string &s, double *out) {
    double dv = 0, mv = 0, sv = 0;
    if (!to_double(d, &dv) || !to_double(m, &mv) || !to_double(s, &sv)) return false;
    if (mv < 0 || mv >= 60 || sv < 0 || sv >= 60.001) return false;
    const double mag = std::fabs(dv) + mv / 60.0 + sv / 3600.0;
    *out = (d[0] == '-') ? -mag : mag;
    return true;
}

}  // namespace

PosFile parse_pos(std::istream &in, ut::gnss::Diagnostics *diag) {
    PosFile pos;
    std::string line;
    std::size_t n = 0;
    long long data_lines = 0;
    const auto warn = [&](const std::string &msg) {
        if (diag) diag->warn(n, msg);
    };
    while (std::getline(in, line)) {
        ++n;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (line.find_first_not_of(" \t") == std::string::npos) continue;
        if (line[0] == '%') {
            read_header(line, &pos);
            continue;
        }
        if (line[0] == '$') throw std::runtime_error("NMEA output (out-solformat=nmea) is not supported");
        ++data_lines;
        const std::vector<std::string> t = tokens(line);
        if (t.size() < 2) {
            warn("too few fields");
            continue;
        }
        PosEpoch e;
        if (!parse_time(t[0], t[1], pos.time_system, &e.time)) {
            warn("malformed time '" + t[0] + " " + t[1] + "'");
            continue;
        }
        if (pos.coordinates == PosFile::Coordinates::kUnknown) {
            double x = 0.0;
            if (t.size() < 5 || !to_double(t[2], &x)) {
                warn("no coordinates");
                continue;
            }
            // No column header: guess the layout from the first value and keep it.
            // d m s writes whole minutes where decimal degrees write the longitude.
            double second = 0.0;
            const bool whole = to_double(t[3], &second) && second == std::floor(second) &&
                               t[3].find('.') == std::string::npos;
            pos.coordinates = std::fabs(x) > 1.0e6 ? PosFile::Coordinates::kEcef
                              : whole              ? PosFile::Coordinates::kLlhDms
                                                   : PosFile::Coordinates::kLlhDeg;
        }
        const std::size_t ncoord = pos.coordinates == PosFile::Coordinates::kLlhDms ? 7 : 3;
        if (t.size() < 2 + ncoord + 2) {
            warn("too few fields for the solution columns");
            continue;
        }
        double v[3];
        bool ok = true;
        if (pos.coordinates == PosFile::Coordinates::kLlhDms) {
            ok = dms_to_deg(t[2], t[3], t[4], &v[0]) && dms_to_deg(t[5], t[6], t[7], &v[1]) &&
                 to_double(t[8], &v[2]);
        } else {
            for (int k = 0; k < 3 && ok; ++k) ok = to_double(t[static_cast<std::size_t>(2 + k)], &v[k]);
        }
        if (!ok || !to_int(t[2 + ncoord], &e.quality) || !to_int(t[3 + ncoord], &e.num_sats)) {
            warn("malformed solution columns");
            continue;
        }
        if (e.quality < 1 || e.quality > 6 || e.num_sats < 0) {
            warn("solution quality " + t[2 + ncoord] + " outside 1..6");
            continue;
        }
        if (pos.coordinates == PosFile::Coordinates::kEcef) {
            e.ecef_m = Eigen::Vector3d(v[0], v[1], v[2]);
            if (e.ecef_m.norm() < 6.0e6 || e.ecef_m.norm() > 7.0e6) {
                warn("ECEF position not near the Earth's surface");
                continue;
            }
        } else {
            if (std::fabs(v[0]) > 90.0 || std::fabs(v[1]) > 360.0 || std::fabs(v[2]) > 1.0e5) {
                warn("latitude/longitude/height out of range");
                continue;
            }
            e.ecef_m = ut::geodetic_to_ecef({v[0] * kPi / 180.0, v[1] * kPi / 180.0, v[2]});
        }
        pos.epochs.push_back(e);
    }
    if (pos.coordinates == PosFile::Coordinates::kUnknown && data_lines == 0 && pos.epochs.empty() &&
        !pos.obs_start)
        throw std::runtime_error("not an RTKLIB position file (no header and no solution lines)");
    return pos;
}

PosFile read_pos(const std::string &path, ut::gnss::Diagnostics *diag) {
    std::ifstream in(path);
    if (!in) throw std::runtime_error(path + ": cannot open");
    if (diag) diag->source = path;
    try {
        return parse_pos(in, diag);
    } catch (const std::runtime_error &e) {
        throw std::runtime_error(path + ": " + e.what());
    }
}

PosConversion pos_to_epochs_csv(const PosFile &pos, const ut::gnss::Truth *truth, const std::string &mode) {
    PosConversion c;
    std::ostringstream csv;
    csv << "gps_week,tow_s,mode,status,lat_deg,lon_deg,height_m,num_used,hpl_m,vpl_m,utpl_3d_m,utpl_h_m,"
           "utpl_v_m,arc_id,err_e_m,err_n_m,err_u_m,err_h_m,err_3d_m\n";
    for (const PosEpoch &e : pos.epochs) {
        const ut::Geodetic g = ut::ecef_to_geodetic(e.ecef_m);
        csv << e.time.week << ',' << format_fixed(e.time.tow_s, 3) << ',' << mode << ",ok,"
            << format_fixed(g.lat_rad * 180.0 / kPi, 9) << ',' << format_fixed(g.lon_rad * 180.0 / kPi, 9)
            << ',' << format_fixed(g.height_m, 3) << ',' << e.num_sats << ",,,,,,,";
        const std::optional<Eigen::Vector3d> tp = truth ? truth->position_at(e.time) : std::nullopt;
        if (tp) {
            const ut::Geodetic tg = ut::ecef_to_geodetic(*tp);
            const Eigen::Vector3d d = ut::ecef_to_enu_rotation(tg.lat_rad, tg.lon_rad) * (e.ecef_m - *tp);
            csv << format_fixed(d(0), 3) << ',' << format_fixed(d(1), 3) << ',' << format_fixed(d(2), 3)
                << ',' << format_fixed(std::hypot(d(0), d(1)), 3) << ',' << format_fixed(d.norm(), 3) << "\n";
            ++c.with_truth;
        } else {
            csv << ",,,,\n";
        }
        ++c.rows;
    }
    c.csv = csv.str();
    return c;
}

}  // namespace ut_report
