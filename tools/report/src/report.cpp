#include "report.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <map>
#include <ostream>
#include <set>
#include <sstream>
#include <stdexcept>

#include <sys/stat.h>

#include "cdf_plot.hpp"
#include "plot_common.hpp"
#include "urbantrench_tools/safe_output.hpp"

namespace ut_report {

namespace {

const char *const kContractModes[] = {"standard", "los-only", "corrected", "probabilistic"};

double share_or_nan(long long part, long long whole) {
    return whole > 0 ? static_cast<double>(part) / static_cast<double>(whole) : std::nan("");
}

bool file_exists(const std::string &path) {
    struct stat st {};
    return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

void make_dirs(const std::string &path) {
    std::string partial;
    std::stringstream ss(path);
    std::string part;
    if (!path.empty() && path[0] == '/') partial = "/";
    while (std::getline(ss, part, '/')) {
        if (part.empty()) continue;
        partial += part + "/";
        if (::mkdir(partial.c_str(), 0775) != 0 && errno != EEXIST)
            throw std::runtime_error("cannot create folder " + partial + ": " + std::strerror(errno));
    }
}

std::string pct(double share, int digits = 2) {
    return std::isfinite(share) ? format_fixed(100.0 * share, digits) + "%" : "-";
}

std::string metres(double v) {
    return std::isfinite(v) ? format_fixed(v, 2) : "-";
}

std::string pl_title(PlKind k) {
    switch (k) {
        case PlKind::kHpl:
            return "HPL";
        case PlKind::kVpl:
            return "VPL";
        case PlKind::kUtplH:
            return "UTPL H";
        case PlKind::kUtplV:
            return "UTPL V";
        case PlKind::kUtpl3d:
            return "UTPL 3D";
    }
    return "?";
}

std::string component_title(ErrorComponent c) {
    switch (c) {
        case ErrorComponent::kHorizontal:
            return "horizontal";
        case ErrorComponent::kVertical:
            return "vertical";
        case ErrorComponent::k3d:
            return "3D";
    }
    return "?";
}

long long time_key_ms(double tow_s) {
    return std::llround(tow_s * 1000.0);
}

int index_of(const char *const *names, int n, const std::string &word) {
    for (int i = 0; i < n; ++i)
        if (word == names[i]) return i;
    return -1;
}

const char *const kRowNames[] = {"los", "one", "two", "blocked", "none"};
const char *const kColNames[] = {"los", "one", "two", "multi", "diffracted", "blocked"};

}  // namespace

double PlCheck::mi_rate() const {
    return share_or_nan(regions.misleading_total(), epochs);
}
double PlCheck::hmi_rate() const {
    return share_or_nan(regions.of(Region::kHazardous), epochs);
}
double PlCheck::available_rate() const {
    return share_or_nan(
        regions.of(Region::kNominal) + regions.of(Region::kMisleading) + regions.of(Region::kHazardous),
        epochs);
}

const PlCheck *ModeStats::check(PlKind k) const {
    for (const PlCheck &c : checks)
        if (c.pl == k) return &c;
    return nullptr;
}

std::vector<std::string> modes_in(const std::vector<EpochRecord> &epochs) {
    std::set<std::string> present;
    std::vector<std::string> extra;
    for (const EpochRecord &e : epochs) {
        if (present.insert(e.mode).second && index_of(kContractModes, 4, e.mode) < 0) extra.push_back(e.mode);
    }
    std::vector<std::string> out;
    for (const char *m : kContractModes)
        if (present.count(m)) out.push_back(m);
    out.insert(out.end(), extra.begin(), extra.end());
    return out;
}

ModeStats compute_mode_stats(const std::vector<EpochRecord> &epochs, const std::string &mode,
                             const ReportOptions &opt) {
    ModeStats s;
    s.mode = mode;
    std::vector<double> h, e3;
    for (const EpochRecord &e : epochs) {
        if (e.mode != mode) continue;
        ++s.epochs;
        if (e.status == "integrity_failed") ++s.integrity_failed;
        if (!e.solved()) continue;
        ++s.solved;
        s.fde_exclusions += e.fde_excluded;
        if (e.fde_excluded > 0) ++s.fde_epochs;
        if (std::isfinite(e.err_h_m)) h.push_back(e.err_h_m);
        if (std::isfinite(e.err_3d_m)) e3.push_back(e.err_3d_m);
    }
    s.with_truth = static_cast<long long>(h.size());
    s.availability = s.epochs > 0 ? static_cast<double>(s.solved) / static_cast<double>(s.epochs) : 0.0;
    s.h50 = percentile(h, 50);
    s.h68 = percentile(h, 68);
    s.h95 = percentile(h, 95);
    s.hmax = percentile(h, 100);
    s.e3d50 = percentile(e3, 50);
    s.e3d68 = percentile(e3, 68);
    s.e3d95 = percentile(e3, 95);
    s.e3dmax = percentile(e3, 100);
    const struct {
        PlKind pl;
        ErrorComponent comp;
        double al;
    } pairs[] = {{PlKind::kHpl, ErrorComponent::kHorizontal, opt.al_h_m},
                 {PlKind::kVpl, ErrorComponent::kVertical, opt.al_v_m},
                 {PlKind::kUtplH, ErrorComponent::kHorizontal, opt.al_h_m},
                 {PlKind::kUtplV, ErrorComponent::kVertical, opt.al_v_m},
                 {PlKind::kUtpl3d, ErrorComponent::k3d, opt.al_3d_m}};
    for (const auto &p : pairs) {
        PlCheck c;
        c.pl = p.pl;
        c.component = p.comp;
        c.alert_limit_m = p.al;
        const PairSelection sel = select_pairs(epochs, mode, p.comp, p.pl);
        c.epochs = static_cast<long long>(sel.pairs.size());
        c.regions = count_regions(sel.pairs, p.al);
        std::vector<double> pl_values;
        long long below = 0;
        for (const EpochRecord &e : epochs) {
            const double v = pl_value_m(e, p.pl);
            if (e.mode != mode || !e.solved() || !std::isfinite(v)) continue;
            pl_values.push_back(v);
            if (v < p.al) ++below;
        }
        c.pl_epochs = static_cast<long long>(pl_values.size());
        c.pl50_m = percentile(pl_values, 50);
        c.pl95_m = percentile(pl_values, 95);
        c.pl_below_al = share_or_nan(below, c.pl_epochs);
        s.checks.push_back(c);
    }
    return s;
}

const char *ConfusionMatrix::row_name(int r) {
    return kRowNames[r];
}
const char *ConfusionMatrix::col_name(int c) {
    return kColNames[c];
}

long long ConfusionMatrix::total() const {
    long long n = 0;
    for (const auto &row : count)
        for (const long long v : row) n += v;
    return n;
}

double ConfusionMatrix::agreement() const {
    long long diag = count[0][0] + count[1][1] + count[2][2] + count[3][5];
    long long n = 0;
    for (int r = 0; r < 4; ++r)
        for (const long long v : count[static_cast<std::size_t>(r)]) n += v;
    return share_or_nan(diag, n);
}

long long ConfusionMatrix::los_but_truth_nlos() const {
    long long n = 0;
    for (int c = 1; c < kCols; ++c) n += count[0][static_cast<std::size_t>(c)];
    return n;
}

long long ConfusionMatrix::nlos_but_truth_los() const {
    return count[1][0] + count[2][0] + count[3][0];
}

ConfusionMatrix confusion_matrix(const CsvTable &satellites, const CsvTable &sat_truth) {
    ConfusionMatrix m;
    using Key = std::pair<long long, std::string>;
    std::map<Key, int> truth;  // -1: unknown word
    std::map<Key, bool> truth_tracked;
    {
        const std::size_t c_tow = sat_truth.column("tow_s"), c_sat = sat_truth.column("sat"),
                          c_path = sat_truth.column("truth_path");
        const bool has_tracked = sat_truth.has_column("tracked");
        const std::size_t c_tr = has_tracked ? sat_truth.column("tracked") : 0;
        for (std::size_t r = 0; r < sat_truth.row_count(); ++r) {
            const Key k{time_key_ms(sat_truth.number(r, c_tow)), sat_truth.text(r, c_sat)};
            const int col = index_of(kColNames, ConfusionMatrix::kCols, sat_truth.text(r, c_path));
            if (!truth.emplace(k, col).second) {
                ++m.duplicate_keys;
                continue;
            }
            truth_tracked[k] = !has_tracked || sat_truth.text(r, c_tr) == "1";
        }
    }
    std::set<Key> seen;
    const std::size_t c_tow = satellites.column("tow_s"), c_sat = satellites.column("sat"),
                      c_path = satellites.column("trench_path");
    for (std::size_t r = 0; r < satellites.row_count(); ++r) {
        const Key k{time_key_ms(satellites.number(r, c_tow)), satellites.text(r, c_sat)};
        if (!seen.insert(k).second) {
            ++m.duplicate_keys;
            continue;
        }
        const auto it = truth.find(k);
        if (it == truth.end()) {
            ++m.replay_only;
            continue;
        }
        const int row = index_of(kRowNames, ConfusionMatrix::kRows, satellites.text(r, c_path));
        if (row < 0 || it->second < 0) {
            ++m.unknown_label;
            continue;
        }
        ++m.count[static_cast<std::size_t>(row)][static_cast<std::size_t>(it->second)];
        ++m.matched;
    }
    for (const auto &t : truth)
        if (truth_tracked[t.first] && !seen.count(t.first)) ++m.truth_only_tracked;
    return m;
}

std::string markdown_table(const std::vector<std::string> &header,
                           const std::vector<std::vector<std::string>> &rows,
                           const std::vector<bool> &right_align) {
    // Widths in code points, so a "≤" or "µ" does not push the pipes out of line.
    const auto width = [](const std::string &s) {
        std::size_t n = 0;
        for (const char c : s)
            if ((static_cast<unsigned char>(c) & 0xC0) != 0x80) ++n;
        return n;
    };
    std::vector<std::size_t> w(header.size(), 3);
    for (std::size_t i = 0; i < header.size(); ++i) w[i] = std::max(w[i], width(header[i]));
    for (const auto &row : rows)
        for (std::size_t i = 0; i < row.size() && i < w.size(); ++i) w[i] = std::max(w[i], width(row[i]));
    const auto cell = [&](const std::string &s, std::size_t i) {
        const std::string pad(w[i] - width(s), ' ');
        return (i < right_align.size() && right_align[i]) ? pad + s : s + pad;
    };
    std::ostringstream out;
    out << "|";
    for (std::size_t i = 0; i < header.size(); ++i) out << " " << cell(header[i], i) << " |";
    out << "\n|";
    for (std::size_t i = 0; i < header.size(); ++i) {
        const bool right = i < right_align.size() && right_align[i];
        out << (right ? " " + std::string(w[i] - 1, '-') + ":" : " " + std::string(w[i], '-')) << " |";
    }
    out << "\n";
    for (const auto &row : rows) {
        out << "|";
        for (std::size_t i = 0; i < header.size(); ++i)
            out << " " << cell(i < row.size() ? row[i] : "", i) << " |";
        out << "\n";
    }
    return out.str();
}

namespace {

// The report's warnings: each printed on the log and counted.
struct Warnings {
    std::ostream &log;
    int count = 0;
    void operator()(const std::string &w) {
        log << "utrench-report: warning: " << w << "\n";
        ++count;
    }
};

// The epochs of other solvers (--extra-epochs), kept where they are replay epochs.
struct ExtraSolvers {
    std::vector<EpochRecord> records;
    std::vector<ModeStats> stats;
    std::vector<std::string> lines;  // one per mode, for the report
};

// Reads --extra-epochs against the replay's epochs and modes (stats).
ExtraSolvers load_extra_epochs(const ReportOptions &opt, const std::vector<EpochRecord> &epochs,
                               const std::vector<ModeStats> &stats, Warnings &warn) {
    ExtraSolvers x;
    std::vector<EpochRecord> &extra_records = x.records;
    std::vector<ModeStats> &extra_stats = x.stats;
    std::vector<std::string> &extra_lines = x.lines;
    // Other solvers only list the epochs they solved, so their availability is over the
    // replay's epochs (distinct times), and rows at other times would inflate it.
    // Matched within 5 ms, not to the printed millisecond: a receiver epoch at
    // x.8999998 s is x.899 in the replay (truncated) and x.900 in RTKLIB (rounded).
    constexpr double kEpochMatch_s = 0.005;
    const auto epoch_s = [](const EpochRecord &e) { return e.gps_week * 604800.0 + e.tow_s; };
    std::vector<double> replay_times;
    for (const EpochRecord &e : epochs) replay_times.push_back(epoch_s(e));
    std::sort(replay_times.begin(), replay_times.end());
    replay_times.erase(std::unique(replay_times.begin(), replay_times.end(),
                                   [&](double a, double b) { return b - a <= kEpochMatch_s; }),
                       replay_times.end());
    const auto is_replay_epoch = [&](double t_s) {
        const auto it = std::lower_bound(replay_times.begin(), replay_times.end(), t_s - kEpochMatch_s);
        return it != replay_times.end() && *it <= t_s + kEpochMatch_s;
    };
    for (const std::string &path : opt.extra_epochs) {
        if (!file_exists(path)) throw std::runtime_error(path + ": not found (--extra-epochs)");
        std::vector<EpochRecord> kept;
        long long outside = 0;
        EpochRejects extra_rejects;
        const std::vector<EpochRecord> extra = load_epochs(path, &extra_rejects);
        if (extra_rejects.total() > 0) warn(path + ": " + extra_rejects.summary());
        for (const EpochRecord &e : extra) {
            if (is_replay_epoch(epoch_s(e)))
                kept.push_back(e);
            else
                ++outside;
        }
        if (outside > 0)
            warn(path + ": " + std::to_string(outside) +
                 " rows at times that are not replay epochs, left out");
        for (const std::string &mode : modes_in(kept)) {
            for (const ModeStats &s : stats)
                if (s.mode == mode)
                    throw std::runtime_error(path + ": mode " + mode + " is already in epochs.csv");
            for (const ModeStats &s : extra_stats)
                if (s.mode == mode) throw std::runtime_error(path + ": mode " + mode + " given twice");
            ModeStats s = compute_mode_stats(kept, mode, opt);
            if (s.epochs != s.solved || s.epochs > static_cast<long long>(replay_times.size()))
                warn(path + ": mode " + mode +
                     " has unsolved or repeated rows; availability counts solved rows");
            s.epochs = static_cast<long long>(replay_times.size());
            s.availability = share_or_nan(s.solved, s.epochs);
            extra_lines.push_back("`" + mode + "` from `" + path + "`: " + std::to_string(s.solved) +
                                  " solutions at the " + std::to_string(s.epochs) + " replay epochs");
            extra_stats.push_back(s);
        }
        extra_records.insert(extra_records.end(), kept.begin(), kept.end());
    }
    return x;
}

// Where the replay's own summary.csv disagrees with the numbers recomputed here (those that do
// not depend on a percentile convention): a disagreement means the two tools read the epochs
// differently.
std::vector<std::string> cross_check_summary(const ReportOptions &opt, const std::vector<ModeStats> &stats,
                                             Warnings &warn) {
    std::vector<std::string> cross_check_notes;
    const std::string replay_summary = opt.replay_dir + "/summary.csv";
    if (file_exists(replay_summary)) {
        try {
            const CsvTable t = CsvTable::read(replay_summary);
            if (t.has_column("mode")) {
                const std::size_t c_mode = t.column("mode");
                for (std::size_t r = 0; r < t.row_count(); ++r) {
                    for (const ModeStats &s : stats) {
                        if (s.mode != t.text(r, c_mode)) continue;
                        const struct {
                            const char *col;
                            double mine;
                            double tol;
                        } checks[] = {{"availability", s.availability, 1e-3},
                                      {"hmax_m", s.hmax, 0.01},
                                      {"e3dmax_m", s.e3dmax, 0.01}};
                        for (const auto &c : checks) {
                            if (!t.has_column(c.col)) continue;
                            const double theirs = t.number(r, t.column(c.col));
                            if (std::isfinite(theirs) && std::isfinite(c.mine) &&
                                std::fabs(theirs - c.mine) > c.tol) {
                                const std::string note = "mode " + s.mode + ": replay summary " + c.col +
                                                         " = " + format_fixed(theirs, 4) + ", recomputed " +
                                                         format_fixed(c.mine, 4);
                                cross_check_notes.push_back(note);
                                warn(note);
                            }
                        }
                    }
                }
            }
        } catch (const std::exception &e) {
            warn(std::string("replay summary.csv unreadable, not cross-checked: ") + e.what());
        }
    }

    return cross_check_notes;
}

// The error CDFs, all modes on one plot (horizontal and 3D). False when no epoch has truth.
bool write_cdfs(const ReportOptions &opt, const std::vector<ModeStats> &all_stats,
                const std::vector<EpochRecord> &all_epochs, long long any_truth, const std::string &out) {
    bool have_cdf = false;
    if (any_truth > 0) {
        for (const ErrorComponent comp : {ErrorComponent::kHorizontal, ErrorComponent::k3d}) {
            std::vector<CdfSeries> series;
            for (const ModeStats &s : all_stats) {
                CdfSeries cs{s.mode, {}};
                for (const EpochRecord &e : all_epochs)
                    if (e.mode == s.mode && e.solved()) cs.values_m.push_back(component_error_m(e, comp));
                series.push_back(std::move(cs));
            }
            CdfOptions co;
            const bool horizontal = comp == ErrorComponent::kHorizontal;
            co.title =
                horizontal ? "Horizontal position error CDF, all modes" : "3D position error CDF, all modes";
            co.x_label = horizontal ? "Horizontal position error" : "3D position error";
            co.credit = opt.credit;
            const std::string stem = out + (horizontal ? "cdf_h" : "cdf_3d");
            write_cdf_plot(series, co, stem + ".png", stem + ".svg");
        }
        have_cdf = true;
    }

    return have_cdf;
}

// One Stanford diagram of the report.
struct Diagram {
    std::string mode, file, caption;
    PlKind pl;
    StanfordResult result;
};

// The Stanford diagrams: the standard HPL for every mode that has one, UTPL where present.
std::vector<Diagram> write_diagrams(const ReportOptions &opt, const std::vector<EpochRecord> &epochs,
                                    const std::vector<ModeStats> &stats, const std::string &out,
                                    Warnings &warn) {
    std::vector<Diagram> diagrams;
    for (const ModeStats &s : stats) {
        const struct {
            PlKind pl;
            ErrorComponent comp;
            double al;
            const char *suffix;
        } wanted[] = {{PlKind::kHpl, ErrorComponent::kHorizontal, opt.al_h_m, "hpl_h"},
                      {PlKind::kUtplH, ErrorComponent::kHorizontal, opt.al_h_m, "utpl_h_h"},
                      {PlKind::kUtpl3d, ErrorComponent::k3d, opt.al_3d_m, "utpl_3d_3d"}};
        for (const auto &w : wanted) {
            const PairSelection sel = select_pairs(epochs, s.mode, w.comp, w.pl);
            if (sel.pairs.empty()) continue;
            StanfordOptions so;
            so.title = "Stanford diagram, " + s.mode + " mode: " + pl_title(w.pl) + " vs " +
                       component_title(w.comp) + " error";
            so.error_label =
                w.comp == ErrorComponent::k3d ? "3D position error" : "Horizontal position error";
            so.pl_label = pl_title(w.pl);
            so.credit = opt.credit;
            so.alert_limit_m = w.al;
            // 60 m shows a 40 m AL well; a larger AL keeps the same share of room past it.
            so.axis_max_m =
                opt.stanford_range_set ? opt.stanford_range_m : std::max(60.0, nice_ceiling(1.5 * w.al));
            so.bin_m = opt.bin_m;
            so.no_solution_epochs = sel.no_solution;
            const std::string file = "stanford_" + s.mode + "_" + w.suffix;
            Diagram d{s.mode, file, pl_title(w.pl) + " vs " + component_title(w.comp) + " error", w.pl,
                      write_stanford(sel.pairs, so, out + file)};
            for (const std::string &msg : d.result.warnings) warn(file + ": " + msg);
            diagrams.push_back(std::move(d));
        }
    }

    return diagrams;
}

// The confusion matrix of the trench's paths against the simulator's truth (--sim), and
// confusion.csv. False when there is none.
bool write_confusion(const ReportOptions &opt, const std::string &out, Warnings &warn,
                     ConfusionMatrix *cm_out) {
    bool have_confusion = false;
    ConfusionMatrix &cm = *cm_out;
    if (!opt.sim_dir.empty()) {
        const std::string truth_path = opt.sim_dir + "/sat_truth.csv",
                          sats_path = opt.replay_dir + "/satellites.csv";
        if (!file_exists(truth_path)) {
            warn(truth_path + " not found: no confusion matrix");
        } else if (!file_exists(sats_path)) {
            warn(sats_path + " not found: no confusion matrix");
        } else {
            cm = confusion_matrix(CsvTable::read(sats_path), CsvTable::read(truth_path));
            have_confusion = true;
            if (cm.matched == 0)
                warn(
                    "no (tow_s, sat) of satellites.csv matched sat_truth.csv: is --sim the run that made the "
                    "replay's input?");
            if (cm.unknown_label > 0)
                warn(std::to_string(cm.unknown_label) +
                     " joined rows with a path word outside the contract, skipped");
            if (cm.duplicate_keys > 0)
                warn(std::to_string(cm.duplicate_keys) + " repeated (tow_s, sat) rows, first kept");
            std::ostringstream csv;
            csv << "trench_path";
            for (int c = 0; c < ConfusionMatrix::kCols; ++c) csv << ",truth_" << ConfusionMatrix::col_name(c);
            csv << "\n";
            for (int r = 0; r < ConfusionMatrix::kRows; ++r) {
                csv << ConfusionMatrix::row_name(r);
                for (int c = 0; c < ConfusionMatrix::kCols; ++c)
                    csv << ',' << cm.count[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)];
                csv << "\n";
            }
            write_file_atomic(out + "confusion.csv", csv.str());
        }
    }

    return have_confusion;
}

// summary.csv and summary.json.
void write_summary_files(const ReportOptions &opt, const std::vector<ModeStats> &all_stats,
                         bool have_confusion, const ConfusionMatrix &cm, const std::string &out) {
    const PlKind kPls[] = {PlKind::kHpl, PlKind::kVpl, PlKind::kUtplH, PlKind::kUtplV, PlKind::kUtpl3d};
    {
        std::ostringstream csv;
        csv << "mode,epochs,solved,availability,with_truth,h50_m,h68_m,h95_m,hmax_m,e3d50_m,e3d68_m,e3d95_m,"
               "e3dmax_m";
        for (const PlKind k : kPls) {
            const std::string p = pl_word(k);
            csv << "," << p << "_epochs," << p << "_available," << p << "_mi_rate," << p << "_hmi_rate," << p
                << "_pl_epochs," << p << "_pl50_m," << p << "_pl95_m," << p << "_pl_below_al";
        }
        csv << ",fde_exclusions,fde_epochs,integrity_failed\n";
        for (const ModeStats &s : all_stats) {
            csv << s.mode << ',' << s.epochs << ',' << s.solved << ',' << format_fixed(s.availability, 6)
                << ',' << s.with_truth;
            for (const double v : {s.h50, s.h68, s.h95, s.hmax, s.e3d50, s.e3d68, s.e3d95, s.e3dmax})
                csv << ',' << csv_number(v, 3);
            for (const PlKind k : kPls) {
                const PlCheck *c = s.check(k);
                csv << ',' << c->epochs << ',' << csv_number(c->available_rate(), 6) << ','
                    << csv_number(c->mi_rate(), 6) << ',' << csv_number(c->hmi_rate(), 6) << ','
                    << c->pl_epochs << ',' << csv_number(c->pl50_m, 3) << ',' << csv_number(c->pl95_m, 3)
                    << ',' << csv_number(c->pl_below_al, 6);
            }
            csv << ',' << s.fde_exclusions << ',' << s.fde_epochs << ',' << s.integrity_failed << "\n";
        }
        write_file_atomic(out + "summary.csv", csv.str());

        std::ostringstream js;
        js << "{\n  \"alert_limits_m\": {\"horizontal\": " << json_number(opt.al_h_m, 3)
           << ", \"vertical\": " << json_number(opt.al_v_m, 3) << ", \"3d\": " << json_number(opt.al_3d_m, 3)
           << "},\n";
        js << "  \"percentile_method\": \"linear interpolation between closest ranks (type 7)\",\n";
        js << "  \"modes\": [\n";
        for (std::size_t i = 0; i < all_stats.size(); ++i) {
            const ModeStats &s = all_stats[i];
            js << "    {\"mode\": " << json_string(s.mode) << ", \"epochs\": " << s.epochs
               << ", \"solved\": " << s.solved << ", \"availability\": " << json_number(s.availability, 6)
               << ", \"with_truth\": " << s.with_truth << ",\n     \"h50_m\": " << json_number(s.h50, 3)
               << ", \"h68_m\": " << json_number(s.h68, 3) << ", \"h95_m\": " << json_number(s.h95, 3)
               << ", \"hmax_m\": " << json_number(s.hmax, 3)
               << ",\n     \"e3d50_m\": " << json_number(s.e3d50, 3)
               << ", \"e3d68_m\": " << json_number(s.e3d68, 3) << ", \"e3d95_m\": " << json_number(s.e3d95, 3)
               << ", \"e3dmax_m\": " << json_number(s.e3dmax, 3) << ",\n     \"integrity\": {";
            for (std::size_t j = 0; j < s.checks.size(); ++j) {
                const PlCheck &c = s.checks[j];
                js << (j ? ", " : "") << "\n       " << json_string(pl_word(c.pl))
                   << ": {\"component\": " << json_string(component_word(c.component))
                   << ", \"alert_limit_m\": " << json_number(c.alert_limit_m, 3)
                   << ", \"epochs\": " << c.epochs;
                for (int r = 0; r < kRegionCount; ++r)
                    js << ", " << json_string(region_key(static_cast<Region>(r))) << ": "
                       << c.regions.count[static_cast<std::size_t>(r)];
                js << ", \"mi_rate\": " << json_number(c.mi_rate(), 9)
                   << ", \"hmi_rate\": " << json_number(c.hmi_rate(), 9) << ", \"pl_epochs\": " << c.pl_epochs
                   << ", \"pl50_m\": " << json_number(c.pl50_m, 3)
                   << ", \"pl95_m\": " << json_number(c.pl95_m, 3)
                   << ", \"pl_below_al\": " << json_number(c.pl_below_al, 6) << "}";
            }
            js << "}}" << (i + 1 < all_stats.size() ? "," : "") << "\n";
        }
        js << "  ]";
        if (have_confusion) {
            js << ",\n  \"confusion\": {\"matched\": " << cm.matched
               << ", \"replay_only\": " << cm.replay_only
               << ", \"truth_only_tracked\": " << cm.truth_only_tracked
               << ", \"agreement\": " << json_number(cm.agreement(), 6)
               << ", \"los_but_truth_nlos\": " << cm.los_but_truth_nlos()
               << ", \"nlos_but_truth_los\": " << cm.nlos_but_truth_los() << ",\n    \"counts\": {";
            for (int r = 0; r < ConfusionMatrix::kRows; ++r) {
                js << (r ? ", " : "") << "\n      " << json_string(ConfusionMatrix::row_name(r)) << ": {";
                for (int c = 0; c < ConfusionMatrix::kCols; ++c)
                    js << (c ? ", " : "") << json_string(ConfusionMatrix::col_name(c)) << ": "
                       << cm.count[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)];
                js << "}";
            }
            js << "}}";
        }
        js << "\n}\n";
        write_file_atomic(out + "summary.json", js.str());
    }
}

// report.md's sections.
void md_accuracy(const std::vector<ModeStats> &all_stats, const ExtraSolvers &extra, const ReportOptions &opt,
                 const std::vector<std::string> &cross_check_notes, bool have_cdf, std::ostringstream &md) {
    const std::vector<std::string> &extra_lines = extra.lines;
    md << "## Availability and accuracy\n\n";
    md << "Availability is the share of epochs with a position (status `ok`). Error percentiles are over "
          "solved epochs with truth, linear interpolation between closest ranks; all errors in metres.\n\n";
    {
        std::vector<std::vector<std::string>> rows;
        for (const ModeStats &s : all_stats) {
            rows.push_back({s.mode, std::to_string(s.epochs), std::to_string(s.solved),
                            pct(s.availability, 1), metres(s.h50), metres(s.h68), metres(s.h95),
                            metres(s.hmax), metres(s.e3d50), metres(s.e3d68), metres(s.e3d95),
                            metres(s.e3dmax), std::to_string(s.fde_exclusions), std::to_string(s.fde_epochs),
                            std::to_string(s.integrity_failed)});
        }
        md << markdown_table(
            {"mode", "epochs", "solved", "avail.", "H 50", "H 68", "H 95", "H max", "3D 50", "3D 68", "3D 95",
             "3D max", "FDE excl.", "FDE epochs", "integrity failed"},
            rows,
            {false, true, true, true, true, true, true, true, true, true, true, true, true, true, true});
        md << "\nFDE excl.: satellites the mode's fault detection and exclusion left out, summed over its "
              "solved epochs; FDE epochs: solved epochs with at least one; integrity failed: epochs whose "
              "residual test still failed after the allowed exclusions (not counted as solved).\n";
    }
    if (!extra_lines.empty()) {
        md << "\nOther solvers, in the accuracy table and the CDFs only (no protection level); their "
              "availability is over the replay's epochs:\n\n";
        for (const std::string &l : extra_lines) md << "- " << l << "\n";
        for (const std::string &n : opt.extra_notes) md << "- " << n << "\n";
    }
    if (!cross_check_notes.empty()) {
        md << "\nDisagreements with the replay's own summary.csv:\n\n";
        for (const std::string &n : cross_check_notes) md << "- " << n << "\n";
    }
    if (have_cdf) {
        md << "\n![Horizontal error CDF, all modes](cdf_h.png)\n\n";
        md << "3D error CDF: [cdf_3d.png](cdf_3d.png) ([SVG](cdf_3d.svg)); vector version of the horizontal "
              "plot: "
              "[cdf_h.svg](cdf_h.svg).\n";
    }
}

void md_protection_levels(const std::vector<ModeStats> &stats, std::ostringstream &md) {
    md << "\n## Protection levels\n\n";
    md << "Size of each protection level over the solved epochs that have it (no truth needed), and the "
          "share "
          "below the alert limit (integrity availability).\n\n";
    {
        std::vector<std::vector<std::string>> rows;
        for (const ModeStats &s : stats)
            for (const PlCheck &c : s.checks)
                if (c.pl_epochs > 0)
                    rows.push_back({s.mode, pl_title(c.pl), tick_label(c.alert_limit_m),
                                    std::to_string(c.pl_epochs), metres(c.pl50_m), metres(c.pl95_m),
                                    pct(c.pl_below_al)});
        if (rows.empty())
            md << "No epoch carries a protection level.\n";
        else
            md << markdown_table({"mode", "PL", "AL m", "epochs", "PL 50", "PL 95", "PL < AL"}, rows,
                                 {false, false, true, true, true, true, true});
    }
}

void md_integrity(const std::vector<ModeStats> &stats, std::ostringstream &md) {
    md << "\n## Integrity\n\n";
    md << "Each protection level against the error it bounds, over solved epochs that have both. "
          "Regions as in the Stanford diagram: *nominal* PE < PL < AL; *MI* PL <= PE < AL; *HMI* PE >= AL "
          "and "
          "PL < AL; *unavail.* PL >= AL and PE <= PL; *unavail. MI* PL >= AL and PE > PL. "
          "*MI rate* counts every failed bound (MI + HMI + unavail. MI).\n\n";
    {
        std::vector<std::vector<std::string>> rows;
        for (const ModeStats &s : stats) {
            for (const PlCheck &c : s.checks) {
                if (c.epochs == 0) continue;
                const auto n = [&](Region r) { return std::to_string(c.regions.of(r)); };
                rows.push_back({s.mode, pl_title(c.pl), component_title(c.component),
                                tick_label(c.alert_limit_m), std::to_string(c.epochs), n(Region::kNominal),
                                n(Region::kMisleading), n(Region::kHazardous), n(Region::kUnavailable),
                                n(Region::kUnavailableMisleading), pct(c.available_rate()),
                                pct(c.mi_rate(), 3), pct(c.hmi_rate(), 3)});
            }
        }
        if (rows.empty())
            md << "No epoch has both a protection level and a position error.\n";
        else
            md << markdown_table(
                {"mode", "PL", "error", "AL m", "epochs", "nominal", "MI", "HMI", "unavail.", "unavail. MI",
                 "PL < AL", "MI rate", "HMI rate"},
                rows, {false, false, false, true, true, true, true, true, true, true, true, true, true});
    }
}

void md_diagrams(const ReportOptions &opt, const std::vector<Diagram> &diagrams, std::ostringstream &md) {
    if (!diagrams.empty()) {
        md << "\n### Stanford diagrams\n\n";
        md << "Error on x, protection level on y, log colour of the epoch count per " << tick_label(opt.bin_m)
           << " m bin (wider where an automatic range needed it: see each diagram's `bin_m`); epochs beyond "
              "the axes are drawn on the edge and counted in their true region. "
              "Region counts of each diagram are in `<name>_regions.csv` and `.json`.\n";
        for (const Diagram &d : diagrams) {
            md << "\n#### " << d.mode << ": " << d.caption << "\n\n";
            md << "![" << d.mode << " " << d.caption << "](" << d.file << ".png)\n\n";
            md << "[SVG](" << d.file << ".svg) | [regions CSV](" << d.file << "_regions.csv)";
            if (d.result.beyond_axes > 0) md << " | " << d.result.beyond_axes << " epochs beyond the axes";
            md << "\n";
        }
    }
}

void md_confusion(const ConfusionMatrix &cm, std::ostringstream &md) {
    {
        md << "\n## Trench classification against the ray-traced truth\n\n";
        md << "Rows: the trench model's path (replay `satellites.csv`); columns: the simulator's ray-traced "
              "truth "
              "(`sat_truth.csv`), joined on (tow_s, sat). "
           << cm.matched << " satellite-epochs joined; " << cm.replay_only
           << " replay rows had no truth row; " << cm.truth_only_tracked
           << " tracked truth rows were not in the replay.\n\n";
        std::vector<std::vector<std::string>> rows;
        for (int r = 0; r < ConfusionMatrix::kRows; ++r) {
            std::vector<std::string> row{std::string("trench ") + ConfusionMatrix::row_name(r)};
            long long sum = 0;
            for (int c = 0; c < ConfusionMatrix::kCols; ++c) {
                const long long v = cm.count[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)];
                row.push_back(std::to_string(v));
                sum += v;
            }
            row.push_back(std::to_string(sum));
            rows.push_back(row);
        }
        std::vector<std::string> header{"trench \\ truth"};
        for (int c = 0; c < ConfusionMatrix::kCols; ++c) header.push_back(ConfusionMatrix::col_name(c));
        header.push_back("total");
        md << markdown_table(header, rows, {false, true, true, true, true, true, true, true});
        // The same, as shares of each truth column: how the trench model labels what really happened.
        std::array<long long, ConfusionMatrix::kCols> column_total{};
        for (int r = 0; r < ConfusionMatrix::kRows; ++r)
            for (int c = 0; c < ConfusionMatrix::kCols; ++c)
                column_total[static_cast<std::size_t>(c)] +=
                    cm.count[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)];
        std::vector<std::vector<std::string>> share_rows;
        for (int r = 0; r < ConfusionMatrix::kRows; ++r) {
            std::vector<std::string> row{std::string("trench ") + ConfusionMatrix::row_name(r)};
            for (int c = 0; c < ConfusionMatrix::kCols; ++c)
                row.push_back(
                    pct(share_or_nan(cm.count[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)],
                                     column_total[static_cast<std::size_t>(c)]),
                        1));
            share_rows.push_back(row);
        }
        std::vector<std::string> share_header(header.begin(), header.end() - 1);
        share_header[0] = "share of truth column";
        md << "\n" << markdown_table(share_header, share_rows, {false, true, true, true, true, true, true});
        long long with_answer = 0;
        for (int r = 0; r < 4; ++r)
            for (const long long v : cm.count[static_cast<std::size_t>(r)]) with_answer += v;
        md << "\n- Exact agreement (los/one/two/blocked; multi and diffracted never agree), over the "
           << with_answer << " rows with a trench answer: " << pct(cm.agreement(), 1) << "\n";
        md << "- Trench said LOS, truth was not LOS: " << cm.los_but_truth_nlos() << " ("
           << pct(share_or_nan(cm.los_but_truth_nlos(), with_answer), 2) << ")\n";
        md << "- Trench said not LOS, truth was LOS: " << cm.nlos_but_truth_los() << " ("
           << pct(share_or_nan(cm.nlos_but_truth_los(), with_answer), 2) << ")\n";
        md << "\nAs CSV: [confusion.csv](confusion.csv).\n";
    }
}

}  // namespace

int run_report(const ReportOptions &opt, std::ostream &log) {
    Warnings warn{log};
    const std::string epochs_path = opt.replay_dir + "/epochs.csv";
    if (!file_exists(epochs_path))
        throw std::runtime_error(epochs_path + ": not found (is --replay a utrench-replay output folder?)");
    EpochRejects rejects;
    const std::vector<EpochRecord> epochs = load_epochs(epochs_path, &rejects);
    if (rejects.total() > 0) warn(epochs_path + ": " + rejects.summary());
    if (epochs.empty()) throw std::runtime_error(epochs_path + ": no epochs");
    // The report's files are built in a temp folder put in place at the end, so a reader
    // never sees a report of two runs, and a folder that is not a report is not written into.
    const auto slash = opt.out_dir.find_last_of('/');
    if (slash != std::string::npos && slash > 0) make_dirs(opt.out_dir.substr(0, slash));
    ut::io::AtomicDir out_folder;
    if (const std::string e = out_folder.open(opt.out_dir); !e.empty()) throw std::runtime_error(e);
    const std::string out = out_folder.temp_path() + "/";

    std::vector<ModeStats> stats;
    for (const std::string &mode : modes_in(epochs)) stats.push_back(compute_mode_stats(epochs, mode, opt));
    const ExtraSolvers extra = load_extra_epochs(opt, epochs, stats, warn);
    // Accuracy table, CDFs and summary: the replay's modes, then the other solvers.
    std::vector<ModeStats> all_stats = stats;
    all_stats.insert(all_stats.end(), extra.stats.begin(), extra.stats.end());
    std::vector<EpochRecord> all_epochs = epochs;
    all_epochs.insert(all_epochs.end(), extra.records.begin(), extra.records.end());

    long long any_truth = 0;
    for (const ModeStats &s : all_stats) any_truth += s.with_truth;
    if (any_truth == 0)
        warn("epochs.csv has no position errors (replay without truth): accuracy and integrity are empty");

    const std::vector<std::string> cross_check_notes = cross_check_summary(opt, stats, warn);
    const bool have_cdf = write_cdfs(opt, all_stats, all_epochs, any_truth, out);
    const std::vector<Diagram> diagrams = write_diagrams(opt, epochs, stats, out, warn);
    ConfusionMatrix cm;
    const bool have_confusion = write_confusion(opt, out, warn, &cm);
    write_summary_files(opt, all_stats, have_confusion, cm, out);

    // report.md
    std::ostringstream md;
    md << "# UrbanTrench evaluation report\n\n";
    md << "Replay output: `" << opt.replay_dir << "`";
    if (!opt.sim_dir.empty()) md << "; simulator truth: `" << opt.sim_dir << "`";
    md << ".\n\nAlert limits: " << tick_label(opt.al_h_m) << " m horizontal, " << tick_label(opt.al_v_m)
       << " m vertical, " << tick_label(opt.al_3d_m) << " m 3D.\n\n";
    md_accuracy(all_stats, extra, opt, cross_check_notes, have_cdf, md);
    md_protection_levels(stats, md);
    md_integrity(stats, md);
    md_diagrams(opt, diagrams, md);
    if (have_confusion) md_confusion(cm, md);
    md << "\n## Files\n\n[summary.csv](summary.csv), [summary.json](summary.json)";
    if (have_confusion) md << ", [confusion.csv](confusion.csv)";
    md << ".\n";
    if (!opt.credit.empty()) md << "\n---\n\n" << opt.credit << "\n";
    write_file_atomic(out + "report.md", md.str());
    if (const std::string e = out_folder.commit(); !e.empty()) throw std::runtime_error(e);
    log << "utrench-report: wrote " << opt.out_dir << "/report.md (" << stats.size() << " modes, "
        << diagrams.size() << " Stanford diagrams" << (have_confusion ? ", confusion matrix" : "") << ")\n";
    return warn.count;
}

}  // namespace ut_report
