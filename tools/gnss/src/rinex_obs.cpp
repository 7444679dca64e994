#include "ut/gnss/rinex_obs.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "text_fields.hpp"

namespace ut::gnss {

using detail::columns;
using detail::Field;
using detail::trim;

ObsCodePriority ObsCodePriority::defaults() {
    ObsCodePriority p;
    p.pseudorange_codes[System::Gps] = {"C1C", "C1W", "C1P", "C1X", "C1L", "C1S"};
    p.pseudorange_codes[System::Glonass] = {"C1C", "C1P"};
    p.pseudorange_codes[System::Galileo] = {"C1C", "C1X", "C1B"};
    p.pseudorange_codes[System::Beidou] = {"C2I", "C1I", "C2X"};
    p.pseudorange_codes[System::Qzss] = {"C1C", "C1X", "C1L"};
    p.pseudorange_codes[System::Sbas] = {"C1C"};
    p.pseudorange_codes[System::Irnss] = {"C5A"};
    return p;
}

namespace {

constexpr System kAllSystems[] = {System::Gps,  System::Glonass, System::Galileo, System::Beidou,
                                  System::Qzss, System::Sbas,    System::Irnss};

// RINEX 2 observation type -> RINEX 3 code for one system.
std::string map_v2_type(std::string_view t, System sys) {
    if (t.size() != 2) return std::string(t);
    const char kind = t[0];  // C P L D S
    const char band = t[1];
    const bool glo = sys == System::Glonass;
    char attr = 'C';
    char k = kind;
    if (kind == 'P') {
        k = 'C';
        attr = glo ? 'P' : 'W';
    } else if (band == '2' && kind != 'C' && sys == System::Gps) {
        attr = 'W';  // RINEX 2 L2/S2/D2 of GPS come from the P(Y) tracking
    } else if (band == '2' && kind != 'C' && glo) {
        attr = 'P';
    } else if (band == '5' || band == '7' || band == '8' || band == '6') {
        attr = 'X';
    }
    std::string out;
    out += k;
    out += band;
    out += attr;
    return out;
}

struct Reader {
    std::istream &in;
    Diagnostics &diag;
    const ObsReadOptions &opt;
    ObsFile file;
    std::size_t line_no = 0;
    std::string pending;  // a line read ahead that belongs to the next record
    bool has_pending = false;
    // 0 GPST, 1 UTC (RINEX "GLO": the files tag GLONASS epochs in UTC, as RTKLIB reads
    // them), 2 BDT.
    int time_offset_kind = 0;
    bool time_system_given = false;
    // RINEX 2: the shared type list (raw) and per-system mapped codes.
    std::vector<std::string> v2_types;

    bool next_line(std::string *line) {
        if (has_pending) {
            *line = std::move(pending);
            has_pending = false;
            return true;
        }
        if (!std::getline(in, *line)) return false;
        ++line_no;
        detail::strip_cr(*line);
        return true;
    }
    void push_back(std::string line) {
        pending = std::move(line);
        has_pending = true;
    }

    void parse_header() {
        std::string line;
        bool seen_version = false;
        System v3_sys = System::Gps;
        long long v3_remaining = 0;
        long long v2_remaining = 0;
        long long glo_remaining = 0;
        while (next_line(&line)) {
            const std::string_view label = detail::header_label(line);
            if (!seen_version) {
                if (label != "RINEX VERSION / TYPE") {
                    throw std::runtime_error("not a RINEX file: first line is not RINEX VERSION / TYPE");
                }
                double v = 0.0;
                if (detail::double_at(line, 0, 9, &v) != Field::Ok || v < 1.0 || v >= 5.0)
                    throw std::runtime_error("RINEX version unreadable");
                const std::string_view type = columns(line, 20, 1);
                if (type != "O") throw std::runtime_error("not a RINEX observation file (type is not 'O')");
                file.header.version = v;
                const std::string_view sys = columns(line, 40, 1);
                file.header.file_system = sys.empty() || sys[0] == ' ' ? 'G' : sys[0];
                seen_version = true;
                continue;
            }
            if (label == "END OF HEADER") break;
            if (label == "MARKER NAME") {
                file.header.marker_name = std::string(trim(columns(line, 0, 60)));
            } else if (label == "REC # / TYPE / VERS") {
                file.header.receiver_type = std::string(trim(columns(line, 20, 20)));
            } else if (label == "APPROX POSITION XYZ") {
                for (int i = 0; i < 3; ++i) {
                    double v = 0.0;
                    if (detail::double_at(line, 14 * i, 14, &v) == Field::Ok)
                        file.header.approx_position_ecef_m[i] = v;
                }
            } else if (label == "INTERVAL") {
                double v = 0.0;
                if (detail::double_at(line, 0, 10, &v) == Field::Ok && v > 0) file.header.interval_s = v;
            } else if (label == "LEAP SECONDS") {
                long long v = 0;
                if (detail::int_at(line, 0, 6, &v) == Field::Ok && v >= 0 && v < 100)
                    file.header.leap_seconds = static_cast<int>(v);
            } else if (label == "TIME OF FIRST OBS") {
                std::string ts(trim(columns(line, 48, 3)));
                if (!ts.empty()) {
                    file.header.time_system = ts;
                    time_system_given = true;
                }
            } else if (label == "# / TYPES OF OBSERV") {
                long long n = 0;
                if (v2_remaining == 0) {
                    if (detail::int_at(line, 0, 6, &n) != Field::Ok || n < 0 || n > 99) {
                        diag.warn(line_no, "bad # / TYPES OF OBSERV count");
                        continue;
                    }
                    v2_remaining = n;
                    v2_types.clear();
                }
                for (int i = 0; i < 9 && v2_remaining > 0; ++i, --v2_remaining) {
                    std::string t(trim(columns(line, 6 + 6 * i, 6)));
                    if (t.empty()) {
                        diag.warn(line_no, "fewer observation types than announced");
                        v2_remaining = 0;
                        break;
                    }
                    v2_types.push_back(t);
                }
            } else if (label == "SYS / # / OBS TYPES") {
                const std::string_view s = columns(line, 0, 1);
                if (!s.empty() && s[0] != ' ') {
                    const auto sys = system_from_letter(s[0]);
                    long long n = 0;
                    if (!sys || detail::int_at(line, 3, 3, &n) != Field::Ok || n < 0 || n > 99) {
                        diag.warn(line_no, "bad SYS / # / OBS TYPES line (unknown system or count)");
                        v3_remaining = 0;
                        continue;
                    }
                    v3_sys = *sys;
                    v3_remaining = n;
                    file.header.obs_types[v3_sys].clear();
                } else if (v3_remaining == 0) {
                    diag.warn(line_no, "unexpected SYS / # / OBS TYPES continuation line");
                    continue;
                }
                for (int i = 0; i < 13 && v3_remaining > 0; ++i, --v3_remaining) {
                    std::string t(trim(columns(line, 7 + 4 * i, 3)));
                    if (t.size() != 3) {
                        diag.warn(line_no, "fewer observation types than announced");
                        v3_remaining = 0;
                        break;
                    }
                    file.header.obs_types[v3_sys].push_back(t);
                }
            } else if (label == "GLONASS SLOT / FRQ #") {
                long long n = 0;
                if (glo_remaining == 0 && detail::int_at(line, 0, 3, &n) == Field::Ok) glo_remaining = n;
                for (int i = 0; i < 8 && glo_remaining > 0; ++i, --glo_remaining) {
                    const auto id = SatId::parse(trim(columns(line, 4 + 7 * i, 3)));
                    long long k = 0;
                    if (!id || detail::int_at(line, 8 + 7 * i, 2, &k) != Field::Ok || k < -7 || k > 13) break;
                    file.header.glonass_channels[id->prn] = static_cast<int>(k);
                }
            }
        }
        if (!seen_version) throw std::runtime_error("empty file: no RINEX header");
        if (file.header.version < 3.0) {
            for (System s : kAllSystems) {
                auto &codes = file.header.obs_types[s];
                codes.clear();
                for (const auto &t : v2_types) codes.push_back(map_v2_type(t, s));
            }
            if (v2_types.empty()) diag.warn(line_no, "header lists no observation types");
        } else if (file.header.obs_types.empty()) {
            diag.warn(line_no, "header lists no observation types");
        }
        if (!time_system_given) {
            // The format's default for a single-system file is that system's time.
            const char fs = file.header.file_system;
            if (fs == 'R') file.header.time_system = "GLO";
            else if (fs == 'E') file.header.time_system = "GAL";
            else if (fs == 'C') file.header.time_system = "BDT";
            else if (fs == 'J') file.header.time_system = "QZS";
        }
        const std::string &ts = file.header.time_system;
        if (ts == "GLO") time_offset_kind = 1;
        if (ts == "BDT") time_offset_kind = 2;
    }

    GpsTime to_gpst(int y, int mo, int d, int h, int mi, double s) const {
        if (time_offset_kind == 1) return gps_from_utc(y, mo, d, h, mi, s, file.header.leap_seconds);
        GpsTime t = GpsTime::from_calendar(y, mo, d, h, mi, s);
        if (time_offset_kind == 2) t = t.plus_seconds(-kBdtMinusGpst_s);
        return t;
    }

    static bool valid_date(long long y, long long mo, long long d, long long h, long long mi, double s) {
        return y >= 1980 && y <= 2200 && mo >= 1 && mo <= 12 && d >= 1 && d <= 31 && h >= 0 && h <= 23 &&
               mi >= 0 && mi <= 59 && s >= 0.0 && s < 61.0;
    }

    // Per-satellite record: values in the order of types.
    struct Value {
        double v = 0.0;
        bool ok = false;
        int lli = 0;
    };

    void build_observation(const SatId &sat, const std::vector<std::string> &types,
                           const std::vector<Value> &vals, std::size_t rec_line, ObsEpoch *epoch) {
        const auto pit = opt.priority.pseudorange_codes.find(sat.system);
        if (pit == opt.priority.pseudorange_codes.end()) {
            ++file.skipped_satellites;
            return;
        }
        int chosen = -1;
        for (const std::string &code : pit->second) {
            for (std::size_t i = 0; i < types.size() && i < vals.size(); ++i) {
                if (types[i] == code && vals[i].ok && vals[i].v != 0.0) {
                    chosen = static_cast<int>(i);
                    break;
                }
            }
            if (chosen >= 0) break;
        }
        if (chosen < 0) {
            ++file.skipped_satellites;  // no wanted code: normal (e.g. L2-only), not a warning
            return;
        }
        const double pr = vals[chosen].v;
        if (!(pr > 1.0e6 && pr < 1.0e8)) {
            diag.warn(rec_line, sat.str() + ": implausible pseudorange " + std::to_string(pr) + " m skipped");
            ++file.skipped_satellites;
            return;
        }
        SatObservation o;
        o.sat = sat;
        const std::string &code = types[chosen];
        for (std::size_t i = 0; i < 3 && i < code.size(); ++i) o.code[i] = code[i];
        o.pseudorange_m = pr;
        // The companion observable: same band and attribute, else same band.
        auto companion = [&](char kind, int *lli) {
            int same_band = -1;
            for (std::size_t i = 0; i < types.size() && i < vals.size(); ++i) {
                const std::string &t = types[i];
                if (t.size() < 2 || t[0] != kind || t[1] != code[1] || !vals[i].ok || vals[i].v == 0.0)
                    continue;
                if (t.size() >= 3 && code.size() >= 3 && t[2] == code[2]) {
                    if (lli) *lli = vals[i].lli;
                    return vals[i].v;
                }
                if (same_band < 0) same_band = static_cast<int>(i);
            }
            if (same_band >= 0) {
                if (lli) *lli = vals[same_band].lli;
                return vals[same_band].v;
            }
            return std::numeric_limits<double>::quiet_NaN();
        };
        o.carrier_phase_cycles = companion('L', &o.lli);
        o.doppler_hz = companion('D', nullptr);
        o.cn0_dbhz = companion('S', nullptr);
        if (std::isfinite(o.cn0_dbhz) && (o.cn0_dbhz < 0.0 || o.cn0_dbhz > 100.0)) {
            diag.warn(rec_line, sat.str() + ": C/N0 out of range ignored");
            o.cn0_dbhz = std::numeric_limits<double>::quiet_NaN();
        }
        if (sat.system == System::Glonass) {
            const auto it = file.header.glonass_channels.find(sat.prn);
            if (it != file.header.glonass_channels.end()) {
                o.glonass_channel = it->second;
                o.has_glonass_channel = true;
            }
        }
        for (const auto &existing : epoch->sats) {
            if (existing.sat == sat) {
                diag.warn(rec_line, sat.str() + " appears twice in one epoch; second record skipped");
                ++file.skipped_satellites;
                return;
            }
        }
        epoch->sats.push_back(o);
    }

    // Reads values of n types starting at column `first` of line, continuing on further
    // lines every `per_line` values (RINEX 2: 5 per line, RINEX 3: all on one line).
    static void read_values(std::string_view line, std::size_t first, std::size_t count,
                            std::vector<Value> *vals, bool *bad) {
        for (std::size_t i = 0; i < count; ++i) {
            Value v;
            const std::size_t c = first + 16 * i;
            double x = 0.0;
            Field f = detail::double_at(line, c, 14, &x);
            // Values are right-aligned in their 14 columns: one that stops short was cut.
            const std::string_view window = columns(line, c, 14);
            if (f == Field::Ok && (window.size() < 14 || window.back() == ' ')) f = Field::Bad;
            if (f == Field::Ok) {
                v.v = x;
                v.ok = true;
            } else if (f == Field::Bad) {
                *bad = true;
            }
            long long l = 0;
            if (detail::int_at(line, c + 14, 1, &l) == Field::Ok) v.lli = static_cast<int>(l);
            vals->push_back(v);
        }
    }

    // Where the fields of an epoch line stand (0-based column, width), RINEX 2 and 3.
    struct EpochColumns {
        std::size_t year, year_width, month, day, hour, minute, second, flag, nsat, clock, clock_width;
        bool two_digit_year;  // RINEX 2: 80-99 -> 19xx, 00-79 -> 20xx
    };
    static constexpr EpochColumns kV2EpochColumns{1, 2, 4, 7, 10, 13, 15, 28, 29, 68, 12, true};
    static constexpr EpochColumns kV3EpochColumns{2, 4, 7, 10, 13, 16, 18, 31, 32, 41, 15, false};

    // The date, flag, satellite count and optional receiver clock of an epoch line; false
    // when a field is missing or out of range.
    bool parse_epoch_fields(const std::string &line, const EpochColumns &c, ObsEpoch *e, long long *nsat,
                            long long *flag) {
        long long y = 0, mo = 0, d = 0, h = 0, mi = 0;
        double s = 0.0;
        if (detail::int_at(line, c.year, c.year_width, &y) != Field::Ok ||
            detail::int_at(line, c.month, 2, &mo) != Field::Ok ||
            detail::int_at(line, c.day, 2, &d) != Field::Ok ||
            detail::int_at(line, c.hour, 2, &h) != Field::Ok ||
            detail::int_at(line, c.minute, 2, &mi) != Field::Ok ||
            detail::double_at(line, c.second, 11, &s) != Field::Ok ||
            detail::int_at(line, c.flag, 1, flag) != Field::Ok ||
            detail::int_at(line, c.nsat, 3, nsat) != Field::Ok)
            return false;
        if (c.two_digit_year) y += y < 80 ? 2000 : 1900;
        if (!valid_date(y, mo, d, h, mi, s) || *flag < 0 || *flag > 6 || *nsat < 0 || *nsat > 999)
            return false;
        e->time = to_gpst(static_cast<int>(y), static_cast<int>(mo), static_cast<int>(d), static_cast<int>(h),
                          static_cast<int>(mi), s);
        e->flag = static_cast<int>(*flag);
        double clk = 0.0;
        if (detail::double_at(line, c.clock, c.clock_width, &clk) == Field::Ok)
            e->receiver_clock_offset_s = clk;
        return true;
    }

    // ---------------- RINEX 2 ----------------
    // Parses a RINEX 2 epoch line strictly, so that an observation line is never
    // taken for one. Fills the first sat-list part.
    bool parse_v2_epoch_line(const std::string &line, ObsEpoch *e, long long *nsat, long long *flag) {
        if (line.size() < 32) return false;
        for (std::size_t c :
             {std::size_t{0}, std::size_t{3}, std::size_t{6}, std::size_t{9}, std::size_t{12}})
            if (line[c] != ' ') return false;
        return parse_epoch_fields(line, kV2EpochColumns, e, nsat, flag);
    }

    void read_v2() {
        const std::size_t ntypes = v2_types.size();
        const std::size_t lines_per_sat = ntypes == 0 ? 1 : (ntypes + 4) / 5;
        std::string line;
        bool resyncing = false;
        while (next_line(&line)) {
            if (trim(line).empty()) continue;
            ObsEpoch e;
            e.line = line_no;
            long long nsat = 0, flag = 0;
            if (!parse_v2_epoch_line(line, &e, &nsat, &flag)) {
                if (!resyncing) diag.warn(line_no, "expected an epoch record; skipping to the next one");
                resyncing = true;
                continue;
            }
            resyncing = false;
            if (flag >= 2 && flag <= 5) {
                // nsat special records follow (header lines, event info): skipped.
                for (long long i = 0; i < nsat; ++i) {
                    if (!next_line(&line)) break;
                    if (flag == 4 && detail::header_label(line) == "# / TYPES OF OBSERV")
                        diag.warn(line_no,
                                  "observation types redefined inside the file; not supported, ignored");
                }
                continue;
            }
            // Satellite list: 12 per line from column 32.
            std::vector<std::optional<SatId>> ids;
            std::string list_line = line;
            bool list_ok = true;
            for (long long i = 0; i < nsat; ++i) {
                if (i > 0 && i % 12 == 0) {
                    if (!next_line(&list_line)) {
                        list_ok = false;
                        break;
                    }
                }
                const std::string_view id_text =
                    columns(list_line, 32 + 3 * static_cast<std::size_t>(i % 12), 3);
                if (id_text.size() < 3) {
                    diag.warn(line_no, "satellite list shorter than the announced count");
                    list_ok = false;
                    break;
                }
                auto id = SatId::parse(id_text);
                const char letter = id_text[0];
                if (!id && letter != ' ' && (letter < '0' || letter > '9')) {
                    diag.warn(line_no,
                              "unknown satellite system '" + std::string(1, letter) + "'; satellite skipped");
                }
                ids.push_back(id);
            }
            if (!list_ok) {
                ++file.skipped_epochs;
                resyncing = true;
                continue;
            }
            bool epoch_broken = false;
            for (std::size_t k = 0; k < ids.size() && !epoch_broken; ++k) {
                std::vector<Value> vals;
                bool bad = false;
                std::size_t rec_line = 0;
                for (std::size_t l = 0; l < lines_per_sat; ++l) {
                    if (!next_line(&line)) {
                        diag.warn(line_no, "file ends inside an epoch");
                        epoch_broken = true;
                        break;
                    }
                    ObsEpoch probe;
                    long long pn = 0, pf = 0;
                    if (parse_v2_epoch_line(line, &probe, &pn, &pf)) {
                        diag.warn(line_no, "epoch record has fewer satellites than announced");
                        push_back(line);
                        epoch_broken = true;
                        break;
                    }
                    if (l == 0) rec_line = line_no;
                    const std::size_t n_here = std::min<std::size_t>(5, ntypes - 5 * l);
                    read_values(line, 0, n_here, &vals, &bad);
                }
                if (epoch_broken) break;
                if (!ids[k]) {
                    ++file.skipped_satellites;
                    continue;
                }
                if (bad) {
                    diag.warn(rec_line, ids[k]->str() + ": malformed observation field; satellite skipped");
                    ++file.skipped_satellites;
                    continue;
                }
                build_observation(*ids[k], file.header.obs_types[ids[k]->system], vals, rec_line, &e);
            }
            finish_epoch(std::move(e));
        }
    }

    void finish_epoch(ObsEpoch e) {
        if (e.flag == 6) return;  // cycle-slip records repeat earlier observations
        if (e.flag == 1 && !opt.keep_power_failure_epochs) return;
        std::sort(e.sats.begin(), e.sats.end(),
                  [](const SatObservation &a, const SatObservation &b) { return a.sat < b.sat; });
        if (!file.epochs.empty() && e.time - file.epochs.back().time <= 0.0) {
            diag.warn(e.line, "epoch not after the previous one; skipped");
            ++file.skipped_epochs;
            return;
        }
        file.epochs.push_back(std::move(e));
    }

    // ---------------- RINEX 3 ----------------
    bool parse_v3_epoch_line(const std::string &line, ObsEpoch *e, long long *nsat, long long *flag) {
        if (line.empty() || line[0] != '>') return false;
        return parse_epoch_fields(line, kV3EpochColumns, e, nsat, flag);
    }

    void read_v3() {
        std::string line;
        bool resyncing = false;
        while (next_line(&line)) {
            if (trim(line).empty()) continue;
            ObsEpoch e;
            e.line = line_no;
            long long nsat = 0, flag = 0;
            if (!parse_v3_epoch_line(line, &e, &nsat, &flag)) {
                if (!resyncing)
                    diag.warn(line_no, "expected an epoch record ('>'); skipping to the next one");
                resyncing = true;
                continue;
            }
            resyncing = false;
            if (flag >= 2 && flag <= 5) {
                for (long long i = 0; i < nsat; ++i) {
                    if (!next_line(&line)) break;
                    if (!line.empty() && line[0] == '>') {
                        diag.warn(line_no, "event record shorter than announced");
                        push_back(line);
                        break;
                    }
                }
                continue;
            }
            for (long long k = 0; k < nsat; ++k) {
                if (!next_line(&line)) {
                    diag.warn(line_no, "file ends inside an epoch");
                    break;
                }
                if (!line.empty() && line[0] == '>') {
                    diag.warn(line_no, "epoch record has fewer satellites than announced");
                    push_back(line);
                    break;
                }
                const std::string_view id_text = columns(line, 0, 3);
                const auto id =
                    id_text.size() == 3 && id_text[0] != ' ' ? SatId::parse(id_text) : std::nullopt;
                if (!id) {
                    diag.warn(line_no, "unknown or malformed satellite id '" + std::string(id_text) +
                                           "'; record skipped");
                    ++file.skipped_satellites;
                    continue;
                }
                const auto tit = file.header.obs_types.find(id->system);
                if (tit == file.header.obs_types.end() || tit->second.empty()) {
                    diag.warn(line_no, id->str() + ": system not declared in SYS / # / OBS TYPES; skipped");
                    ++file.skipped_satellites;
                    continue;
                }
                std::vector<Value> vals;
                bool bad = false;
                read_values(line, 3, tit->second.size(), &vals, &bad);
                if (bad) {
                    diag.warn(line_no, id->str() + ": malformed observation field; satellite skipped");
                    ++file.skipped_satellites;
                    continue;
                }
                build_observation(*id, tit->second, vals, line_no, &e);
            }
            finish_epoch(std::move(e));
        }
    }
};

}  // namespace

ObsFile parse_rinex_obs(std::istream &in, const ObsReadOptions &options, Diagnostics *diag) {
    Diagnostics local;
    Diagnostics &d = diag ? *diag : local;
    Reader r{in, d, options, {}, 0, {}, false, 0, false, {}};
    r.parse_header();
    if (r.file.header.version < 3.0)
        r.read_v2();
    else
        r.read_v3();
    return std::move(r.file);
}

ObsFile parse_rinex_obs_text(const std::string &text, const ObsReadOptions &options, Diagnostics *diag) {
    std::istringstream in(text);
    return parse_rinex_obs(in, options, diag);
}

ObsFile read_rinex_obs(const std::string &path, const ObsReadOptions &options, Diagnostics *diag) {
    std::ifstream in(path);
    if (!in) throw std::runtime_error("cannot open " + path);
    if (diag && diag->source.empty()) diag->source = path;
    return parse_rinex_obs(in, options, diag);
}

}  // namespace ut::gnss
