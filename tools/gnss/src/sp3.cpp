#include "ut/gnss/sp3.hpp"

#include <fstream>
#include <stdexcept>

#include "text_fields.hpp"

namespace ut::gnss {

using detail::Field;

Sp3File parse_sp3(std::istream &in, Diagnostics *diag) {
    Diagnostics local;
    Diagnostics &d = diag ? *diag : local;
    Sp3File f;
    std::string line;
    std::size_t line_no = 0;
    bool have_epoch = false;
    bool seen_time_system = false;
    GpsTime epoch;
    while (std::getline(in, line)) {
        ++line_no;
        detail::strip_cr(line);
        if (line.empty()) continue;
        if (line_no == 1 && line[0] != '#') {
            d.warn(line_no, "not an SP3 file (first line does not start with '#')");
            return f;
        }
        if (line.compare(0, 2, "%c") == 0 && !seen_time_system) {
            const std::string ts(detail::trim(detail::columns(line, 9, 3)));
            if (!ts.empty()) f.time_system = ts;
            seen_time_system = true;
            if (ts != "GPS" && ts != "ccc") d.warn(line_no, "time system " + ts + " is read as GPST");
            continue;
        }
        if (line[0] == '*') {
            long long y = 0, mo = 0, dd = 0, h = 0, mi = 0;
            double s = 0.0;
            have_epoch =
                detail::int_at(line, 3, 4, &y) == Field::Ok && detail::int_at(line, 8, 2, &mo) == Field::Ok &&
                detail::int_at(line, 11, 2, &dd) == Field::Ok &&
                detail::int_at(line, 14, 2, &h) == Field::Ok &&
                detail::int_at(line, 17, 2, &mi) == Field::Ok &&
                detail::double_at(line, 20, 11, &s) == Field::Ok && y >= 1980 && y <= 2200 && mo >= 1 &&
                mo <= 12 && dd >= 1 && dd <= 31 && h >= 0 && h < 24 && mi >= 0 && mi < 60 && s >= 0 && s < 61;
            if (!have_epoch) {
                d.warn(line_no, "malformed SP3 epoch; its records are skipped");
                continue;
            }
            epoch = GpsTime::from_calendar(static_cast<int>(y), static_cast<int>(mo), static_cast<int>(dd),
                                           static_cast<int>(h), static_cast<int>(mi), s);
            continue;
        }
        if (line[0] != 'P') continue;
        if (!have_epoch) {
            d.warn(line_no, "position record without a valid epoch; skipped");
            continue;
        }
        const auto id = SatId::parse(detail::columns(line, 1, 3));
        double x = 0, y = 0, z = 0, c = 0;
        if (!id || detail::double_at(line, 4, 14, &x) != Field::Ok ||
            detail::double_at(line, 18, 14, &y) != Field::Ok ||
            detail::double_at(line, 32, 14, &z) != Field::Ok) {
            d.warn(line_no, "malformed SP3 position record; skipped");
            continue;
        }
        if (x == 0.0 && y == 0.0 && z == 0.0) continue;  // "no position" marker
        Sp3Record r;
        r.time = epoch;
        r.pos_ecef_m = Eigen::Vector3d(x, y, z) * 1e3;
        if (detail::double_at(line, 46, 14, &c) == Field::Ok && c < 999999.0) {
            r.clock_s = c * 1e-6;
            r.has_clock = true;
        }
        f.records[*id].push_back(r);
    }
    return f;
}

Sp3File read_sp3(const std::string &path, Diagnostics *diag) {
    std::ifstream in(path);
    if (!in) throw std::runtime_error("cannot open " + path);
    if (diag && diag->source.empty()) diag->source = path;
    return parse_sp3(in, diag);
}

}  // namespace ut::gnss
