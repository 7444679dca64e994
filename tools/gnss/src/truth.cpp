#include "ut/gnss/truth.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "core/angles.hpp"
#include "core/geodesy.hpp"
#include "text_fields.hpp"

namespace ut::gnss {

namespace {

std::vector<std::string> split(const std::string &line, char sep) {
    std::vector<std::string> out;
    if (sep == ' ') {
        std::istringstream ss(line);
        std::string tok;
        while (ss >> tok) out.push_back(tok);
        return out;
    }
    std::string cur;
    for (char c : line) {
        if (c == sep) {
            out.push_back(std::string(detail::trim(cur)));
            cur.clear();
        } else {
            cur += c;
        }
    }
    out.push_back(std::string(detail::trim(cur)));
    return out;
}

bool number(const std::string &s, double *v) {
    return detail::parse_double(s, v) == detail::Field::Ok;
}

}  // namespace

Truth parse_truth(std::istream &in, const TruthReadOptions &options, Diagnostics *diag) {
    Diagnostics local;
    Diagnostics &d = diag ? *diag : local;
    Truth truth;
    std::string line;
    std::size_t line_no = 0;
    std::map<std::string, std::size_t> col;  // CSV column name -> index
    bool point3_refused = false;
    while (std::getline(in, line)) {
        ++line_no;
        detail::strip_cr(line);
        const std::string_view t = detail::trim(line);
        if (t.empty() || t[0] == '#') continue;
        if (truth.format == TruthFormat::Unknown) {
            if (t.substr(0, 6) == "point3") {
                truth.format = TruthFormat::Point3;
            } else {
                const auto names = split(line, ',');
                for (std::size_t i = 0; i < names.size(); ++i) col[names[i]] = i;
                const bool has_time = col.count("gps_week") && col.count("tow_s");
                if (has_time && col.count("lat_deg") && col.count("lon_deg") && col.count("height_m")) {
                    truth.format = TruthFormat::GeodeticCsv;
                } else if (has_time && col.count("x_m") && col.count("y_m") && col.count("z_m")) {
                    truth.format = TruthFormat::EcefCsv;
                } else {
                    d.warn(line_no,
                           "unknown truth format: expected 'point3 t x y z' lines or a CSV header with "
                           "gps_week,tow_s and lat_deg,lon_deg,height_m or x_m,y_m,z_m");
                    return truth;
                }
                continue;  // the header line
            }
        }
        TruthSample s;
        if (truth.format == TruthFormat::Point3) {
            if (!options.point3_start) {
                if (!point3_refused)
                    d.warn(line_no,
                           "point3 truth needs its start time (GPS week and TOW of t = 0); not read");
                point3_refused = true;
                return truth;
            }
            const auto tok = split(line, ' ');
            double v[4];
            if (tok.size() < 5 || tok[0] != "point3" || !number(tok[1], &v[0]) || !number(tok[2], &v[1]) ||
                !number(tok[3], &v[2]) || !number(tok[4], &v[3])) {
                d.warn(line_no, "malformed point3 line; skipped");
                continue;
            }
            s.time = options.point3_start->plus_seconds(v[0]);
            s.ecef_m = Eigen::Vector3d(v[1], v[2], v[3]);
        } else {
            const auto f = split(line, ',');
            auto get = [&](const char *name, double *v) {
                const auto it = col.find(name);
                return it != col.end() && it->second < f.size() && number(f[it->second], v);
            };
            double week = 0.0, tow = 0.0;
            if (!get("gps_week", &week) || !get("tow_s", &tow) || week < 0 || week > 1e5 || tow < 0 ||
                tow > kSecondsPerWeek + 1.0) {
                d.warn(line_no, "malformed or missing gps_week/tow_s; line skipped");
                continue;
            }
            s.time = GpsTime{static_cast<int>(week), tow}.normalised();
            if (truth.format == TruthFormat::GeodeticCsv) {
                double lat = 0, lon = 0, h = 0;
                if (!get("lat_deg", &lat) || !get("lon_deg", &lon) || !get("height_m", &h) ||
                    std::fabs(lat) > 90.0 || std::fabs(h) > 1e5) {
                    d.warn(line_no, "malformed position; line skipped");
                    continue;
                }
                s.ecef_m = geodetic_to_ecef(Geodetic{lat * kRadPerDeg, lon * kRadPerDeg, h});
                double v = 0.0;
                if (get("lateral_offset_m", &v)) s.lateral_offset_m = v;
                if (get("arc_id", &v) && std::fabs(v) < 9e15) s.arc_id = static_cast<long long>(v);
                if (get("heading_deg", &v)) s.heading_deg = v;
                if (get("speed_m_s", &v)) s.speed_m_s = v;
            } else {
                double x = 0, y = 0, z = 0;
                if (!get("x_m", &x) || !get("y_m", &y) || !get("z_m", &z)) {
                    d.warn(line_no, "malformed position; line skipped");
                    continue;
                }
                s.ecef_m = Eigen::Vector3d(x, y, z);
            }
        }
        const double r = s.ecef_m.norm();
        if (!(r > 6.2e6 && r < 6.5e6)) {
            d.warn(line_no, "position not near the Earth's surface; line skipped");
            continue;
        }
        truth.samples.push_back(s);
    }
    std::stable_sort(truth.samples.begin(), truth.samples.end(),
                     [](const TruthSample &a, const TruthSample &b) { return a.time < b.time; });
    return truth;
}

Truth read_truth(const std::string &path, const TruthReadOptions &options, Diagnostics *diag) {
    std::ifstream in(path);
    if (!in) throw std::runtime_error("cannot open " + path);
    if (diag && diag->source.empty()) diag->source = path;
    return parse_truth(in, options, diag);
}

const TruthSample *Truth::sample_at(const GpsTime &t) const {
    auto it = std::lower_bound(samples.begin(), samples.end(), t,
                               [](const TruthSample &s, const GpsTime &x) { return (s.time - x) < -1e-3; });
    if (it != samples.end() && std::fabs(it->time - t) <= 1e-3) return &*it;
    return nullptr;
}

std::optional<Eigen::Vector3d> Truth::position_at(const GpsTime &t, double max_gap_s) const {
    if (samples.empty()) return std::nullopt;
    if (const TruthSample *s = sample_at(t)) return s->ecef_m;
    auto it = std::lower_bound(samples.begin(), samples.end(), t,
                               [](const TruthSample &s, const GpsTime &x) { return s.time < x; });
    if (it == samples.begin() || it == samples.end()) return std::nullopt;
    const TruthSample &b = *it;
    const TruthSample &a = *(it - 1);
    const double span = b.time - a.time;
    if (!(span > 0.0) || span > max_gap_s) return std::nullopt;
    const double w = (t - a.time) / span;
    return Eigen::Vector3d(a.ecef_m + w * (b.ecef_m - a.ecef_m));
}

}  // namespace ut::gnss
