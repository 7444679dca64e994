#include "ut/gnss/rinex_nav.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "text_fields.hpp"

namespace ut::gnss {

using detail::columns;
using detail::Field;
using detail::trim;

namespace {

// Casts a broadcast integer carried as a float; out-of-range values (corrupt files)
// become -1 instead of undefined behaviour.
int as_int(double x) {
    return x > -1.0e9 && x < 1.0e9 ? static_cast<int>(x) : -1;
}

// Values of a record by index (3 on the first line, then 4 per line) that the format
// leaves unused ("spare"): never read, so neither blank nor garbage there matters.
// IGS broadcast files carry leftovers such as "0.499063314480-269" in them.
bool is_spare(System sys, std::size_t index) {
    switch (sys) {
        case System::Gps:
        case System::Qzss: return index == 29 || index == 30;
        case System::Galileo: return index == 22 || index >= 28;
        case System::Beidou: return index == 20 || index == 22 || index >= 29;
        default: return false;
    }
}

// Values that may be blank besides the spares: the GPS/QZSS fit interval (blank in older
// files, where it means "not known"). Any other blank field drops the record: read as 0
// it would give an orbit or clock that is silently wrong.
bool may_be_blank(System sys, std::size_t index) {
    return is_spare(sys, index) || ((sys == System::Gps || sys == System::Qzss) && index == 28);
}

struct RawRecord {
    std::vector<std::string> lines;
    std::size_t first_line = 0;
};

struct NavReader {
    std::istream &in;
    Diagnostics &diag;
    NavData nav;
    std::size_t line_no = 0;
    char file_type = 'N';  // RINEX 2: 'N' GPS, 'G' GLONASS
    char file_system = 'G';

    bool v3() const { return nav.version >= 3.0; }

    void parse_header() {
        std::string line;
        bool seen_version = false;
        bool have_a = false, have_b = false;
        while (std::getline(in, line)) {
            ++line_no;
            detail::strip_cr(line);
            const std::string_view label = detail::header_label(line);
            if (!seen_version) {
                if (label != "RINEX VERSION / TYPE")
                    throw std::runtime_error("not a RINEX file: first line is not RINEX VERSION / TYPE");
                double v = 0.0;
                if (detail::double_at(line, 0, 9, &v) != Field::Ok || v < 1.0 || v >= 5.0)
                    throw std::runtime_error("RINEX version unreadable");
                nav.version = v;
                const std::string_view type = columns(line, 20, 1);
                if (type.empty()) throw std::runtime_error("RINEX file type missing");
                file_type = type[0];
                if (v >= 3.0) {
                    if (file_type != 'N')
                        throw std::runtime_error("not a RINEX 3 navigation file (type is not 'N')");
                    const std::string_view sys = columns(line, 40, 1);
                    file_system = sys.empty() ? 'M' : sys[0];
                } else {
                    if (file_type == 'N')
                        file_system = 'G';
                    else if (file_type == 'G')
                        file_system = 'R';
                    else if (file_type == 'E')
                        file_system = 'E';
                    else
                        throw std::runtime_error(std::string("unsupported RINEX 2 navigation type '") +
                                                 file_type + "' (GPS 'N' and GLONASS 'G' are read)");
                }
                seen_version = true;
                continue;
            }
            if (label == "END OF HEADER") break;
            if (label == "ION ALPHA" || label == "ION BETA") {
                std::array<double, 4> c{};
                bool ok = true;
                for (int i = 0; i < 4; ++i)
                    ok = ok && detail::double_at(line, 2 + 12 * i, 12, &c[i]) == Field::Ok;
                if (!ok) {
                    diag.warn(line_no, std::string(label) + " unreadable; Klobuchar not available from it");
                    continue;
                }
                if (label == "ION ALPHA") {
                    nav.klobuchar.alpha = c;
                    have_a = true;
                } else {
                    nav.klobuchar.beta = c;
                    have_b = true;
                }
            } else if (label == "IONOSPHERIC CORR") {
                const std::string_view kind = trim(columns(line, 0, 4));
                if (kind != "GPSA" && kind != "GPSB") continue;
                std::array<double, 4> c{};
                bool ok = true;
                for (int i = 0; i < 4; ++i)
                    ok = ok && detail::double_at(line, 5 + 12 * i, 12, &c[i]) == Field::Ok;
                if (!ok) {
                    diag.warn(line_no, "IONOSPHERIC CORR unreadable");
                    continue;
                }
                if (kind == "GPSA") {
                    nav.klobuchar.alpha = c;
                    have_a = true;
                } else {
                    nav.klobuchar.beta = c;
                    have_b = true;
                }
            } else if (label == "LEAP SECONDS") {
                long long v = 0;
                if (detail::int_at(line, 0, 6, &v) == Field::Ok && v >= 0 && v < 100)
                    nav.leap_seconds = static_cast<int>(v);
            }
        }
        if (!seen_version) throw std::runtime_error("empty file: no RINEX header");
        nav.klobuchar.valid = have_a && have_b;
    }

    bool is_record_start(const std::string &line) const {
        if (v3()) return !line.empty() && line[0] != ' ';
        return line.size() > 1 && line[1] >= '0' && line[1] <= '9';
    }

    // Collects records: a first line and its continuation lines.
    std::vector<RawRecord> collect() {
        std::vector<RawRecord> recs;
        std::string line;
        bool orphan_warned = false;
        while (std::getline(in, line)) {
            ++line_no;
            detail::strip_cr(line);
            if (trim(line).empty()) continue;
            if (is_record_start(line)) {
                recs.push_back(RawRecord{{line}, line_no});
                orphan_warned = false;
            } else if (!recs.empty()) {
                recs.back().lines.push_back(line);
            } else if (!orphan_warned) {
                diag.warn(line_no, "continuation line before any record; skipped");
                orphan_warned = true;
            }
        }
        return recs;
    }

    // Reads the epoch of the first line and the values: 3 on the first line, 4 on
    // each continuation line. Spare fields are 0 whatever they hold; a malformed field,
    // or a blank one where the format wants a value, fails the record.
    bool values(const RawRecord &r, System sys, std::size_t need_lines, SatId *sat, int *ymdhm, double *sec,
                std::vector<double> *v) {
        const std::string &l0 = r.lines[0];
        std::size_t val0 = 0, cont0 = 0;
        long long f[6] = {0, 0, 0, 0, 0, 0};
        if (v3()) {
            const auto id = SatId::parse(columns(l0, 0, 3));
            if (!id) {
                diag.warn(r.first_line, "unknown or malformed satellite id '" +
                                            std::string(columns(l0, 0, 3)) + "'; record skipped");
                return false;
            }
            *sat = *id;
            const std::size_t c[6] = {4, 9, 12, 15, 18, 21};
            const std::size_t w[6] = {4, 2, 2, 2, 2, 2};
            for (int i = 0; i < 6; ++i) {
                if (detail::int_at(l0, c[i], w[i], &f[i]) != Field::Ok) {
                    diag.warn(r.first_line, sat->str() + ": malformed epoch; record skipped");
                    return false;
                }
            }
            *sec = static_cast<double>(f[5]);
            val0 = 23;
            cont0 = 4;
        } else {
            long long prn = 0;
            if (detail::int_at(l0, 0, 2, &prn) != Field::Ok || prn < 1 || prn > 99) {
                diag.warn(r.first_line, "malformed PRN; record skipped");
                return false;
            }
            *sat = SatId{
                file_system == 'R' ? System::Glonass : (file_system == 'E' ? System::Galileo : System::Gps),
                static_cast<int>(prn)};
            for (int i = 0; i < 5; ++i) {
                if (detail::int_at(l0, 2 + 3 * static_cast<std::size_t>(i), 3, &f[i]) != Field::Ok) {
                    diag.warn(r.first_line, sat->str() + ": malformed epoch; record skipped");
                    return false;
                }
            }
            if (detail::double_at(l0, 17, 5, sec) != Field::Ok) {
                diag.warn(r.first_line, sat->str() + ": malformed epoch seconds; record skipped");
                return false;
            }
            f[0] += f[0] < 80 ? 2000 : 1900;
            val0 = 22;
            cont0 = 3;
        }
        for (int i = 0; i < 5; ++i) ymdhm[i] = static_cast<int>(f[i]);
        if (f[0] < 1980 || f[0] > 2200 || f[1] < 1 || f[1] > 12 || f[2] < 1 || f[2] > 31 || f[3] < 0 ||
            f[3] > 23 || f[4] < 0 || f[4] > 59 || *sec < 0.0 || *sec >= 61.0) {
            diag.warn(r.first_line, sat->str() + ": epoch out of range; record skipped");
            return false;
        }
        if (r.lines.size() < need_lines + 1) {
            diag.warn(r.first_line, sat->str() + ": truncated record (" + std::to_string(r.lines.size()) +
                                        " of " + std::to_string(need_lines + 1) + " lines); skipped");
            return false;
        }
        v->clear();
        for (std::size_t li = 0; li <= need_lines; ++li) {
            const std::string &l = r.lines[li];
            const std::size_t start = li == 0 ? val0 : cont0;
            const int count = li == 0 ? 3 : 4;
            for (int k = 0; k < count; ++k) {
                double x = 0.0;
                const std::size_t index = v->size();
                if (is_spare(sys, index)) {
                    v->push_back(0.0);
                    continue;
                }
                const std::size_t col = start + 19 * static_cast<std::size_t>(k);
                Field fl = detail::double_at(l, col, 19, &x);
                // Numbers are right-aligned in 19 columns: one that stops short was cut.
                const std::string_view window = columns(l, col, 19);
                if (fl == Field::Ok && (window.size() < 19 || window.back() == ' ')) fl = Field::Bad;
                if (fl == Field::Bad) {
                    diag.warn(r.first_line + li, sat->str() + ": malformed number; record skipped");
                    return false;
                }
                if (fl == Field::Blank && !may_be_blank(sys, index)) {
                    diag.warn(r.first_line + li, sat->str() + ": blank field " + std::to_string(index) +
                                                     " (the format requires a value); record skipped");
                    return false;
                }
                v->push_back(fl == Field::Ok ? x : 0.0);
            }
        }
        return true;
    }

    void interpret(const RawRecord &r) {
        // The system decides the record length, so look at it before reading values.
        System sys = System::Gps;
        if (v3()) {
            const auto s = r.lines[0].empty() ? std::nullopt : system_from_letter(r.lines[0][0]);
            if (!s || r.lines[0][0] == ' ') {
                diag.warn(r.first_line, "unknown satellite system '" +
                                            std::string(columns(r.lines[0], 0, 1)) + "'; record skipped");
                ++nav.skipped_records;
                return;
            }
            sys = *s;
        } else {
            sys = file_system == 'R' ? System::Glonass : (file_system == 'E' ? System::Galileo : System::Gps);
        }
        if (sys == System::Sbas || sys == System::Irnss) {
            ++nav.skipped_records;  // no orbit model for them; counted, one warning per record is noise
            return;
        }
        const std::size_t need = sys == System::Glonass ? 3 : 7;
        SatId sat;
        int ymdhm[5];
        double sec = 0.0;
        std::vector<double> v;
        if (!values(r, sys, need, &sat, ymdhm, &sec, &v)) {
            ++nav.skipped_records;
            return;
        }
        if (sys == System::Glonass) {
            GlonassEphemeris g;
            g.sat = sat;
            g.line = r.first_line;
            g.toe = gps_from_utc(ymdhm[0], ymdhm[1], ymdhm[2], ymdhm[3], ymdhm[4], sec, nav.leap_seconds);
            g.clock_bias_s = v[0];
            g.gamma_n = v[1];
            for (int i = 0; i < 3; ++i) {
                g.pos_m[i] = v[3 + 4 * i] * 1e3;
                g.vel_m_s[i] = v[4 + 4 * i] * 1e3;
                g.acc_m_s2[i] = v[5 + 4 * i] * 1e3;
            }
            g.health = as_int(v[6]);
            double k = v[10];
            // Some receivers write a negative channel k as 256 + k (RTKLIB decodes it so).
            if (k > 128.0 && k < 256.0) k -= 256.0;
            g.frequency_channel = as_int(std::round(k));
            g.age_days = v[14];
            const double r_m =
                std::sqrt(g.pos_m[0] * g.pos_m[0] + g.pos_m[1] * g.pos_m[1] + g.pos_m[2] * g.pos_m[2]);
            if (!(r_m > 1.0e7 && r_m < 5.0e7) || k < -7.0 || k > 13.0 || std::fabs(g.clock_bias_s) > 1.0) {
                diag.warn(r.first_line,
                          sat.str() + ": GLONASS state vector or channel out of range; skipped");
                ++nav.skipped_records;
                return;
            }
            nav.glonass.push_back(g);
            return;
        }
        KeplerEphemeris e;
        e.sat = sat;
        e.line = r.first_line;
        e.af0_s = v[0];
        e.af1_s_s = v[1];
        e.af2_s_s2 = v[2];
        e.iode = as_int(v[3]);
        e.crs_m = v[4];
        e.delta_n_rad_s = v[5];
        e.m0_rad = v[6];
        e.cuc_rad = v[7];
        e.e = v[8];
        e.cus_rad = v[9];
        e.sqrt_a_sqrt_m = v[10];
        e.toe_sow = v[11];
        e.cic_rad = v[12];
        e.omega0_rad = v[13];
        e.cis_rad = v[14];
        e.i0_rad = v[15];
        e.crc_m = v[16];
        e.omega_rad = v[17];
        e.omega_dot_rad_s = v[18];
        e.idot_rad_s = v[19];
        const double week_field = v[21];
        e.accuracy_m = v[23];
        e.health = as_int(v[24]);
        e.group_delay_s = {v[25], sys == System::Gps || sys == System::Qzss ? 0.0 : v[26]};
        if (sys == System::Gps || sys == System::Qzss) {
            e.iodc = as_int(v[26]);
            e.fit_interval_h = v[28];
        } else if (sys == System::Galileo) {
            e.data_sources = as_int(v[20]);
        } else if (sys == System::Beidou) {
            e.iodc = as_int(v[28]);
        }
        if (!(e.sqrt_a_sqrt_m > 1000.0 && e.sqrt_a_sqrt_m < 10000.0) || !(e.e >= 0.0 && e.e < 0.5) ||
            !(e.toe_sow >= 0.0 && e.toe_sow < kSecondsPerWeek + 1.0) || std::fabs(e.af0_s) > 1.0 ||
            !(week_field >= 0.0 && week_field < 1.0e5)) {
            diag.warn(r.first_line, sat.str() + ": orbit parameters out of range; record skipped");
            ++nav.skipped_records;
            return;
        }
        GpsTime toc = GpsTime::from_calendar(ymdhm[0], ymdhm[1], ymdhm[2], ymdhm[3], ymdhm[4], sec);
        int week = as_int(week_field);
        double toe_s = e.toe_sow;
        if (sys == System::Beidou) {
            toc = toc.plus_seconds(-kBdtMinusGpst_s);
            week += kBdtWeekOffset;
            toe_s -= kBdtMinusGpst_s;
        }
        GpsTime toe = GpsTime{week, toe_s}.normalised();
        // Week fields are sometimes that of the transmission, not of toe: keep toe near toc.
        while (toe - toc > kSecondsPerWeek / 2) toe.week -= 1;
        while (toe - toc < -kSecondsPerWeek / 2) toe.week += 1;
        e.toc = toc;
        e.toe = toe;
        nav.kepler.push_back(e);
    }
};

}  // namespace

NavData parse_rinex_nav(std::istream &in, Diagnostics *diag) {
    Diagnostics local;
    NavReader r{in, diag ? *diag : local, {}, 0, 'N', 'G'};
    r.parse_header();
    const std::vector<RawRecord> recs = r.collect();
    for (const RawRecord &rec : recs) r.interpret(rec);
    return std::move(r.nav);
}

NavData parse_rinex_nav_text(const std::string &text, Diagnostics *diag) {
    std::istringstream in(text);
    return parse_rinex_nav(in, diag);
}

NavData read_rinex_nav(const std::string &path, Diagnostics *diag) {
    std::ifstream in(path);
    if (!in) throw std::runtime_error("cannot open " + path);
    if (diag && diag->source.empty()) diag->source = path;
    return parse_rinex_nav(in, diag);
}

}  // namespace ut::gnss
