// The evaluation report: per-mode availability, accuracy and integrity from the replay,
// plots, and the trench classification against the simulator's ray-traced truth.
#pragma once

#include <array>
#include <iosfwd>
#include <string>
#include <vector>

#include "replay_data.hpp"
#include "stanford.hpp"
#include "table_io.hpp"

namespace ut_report {

struct ReportOptions {
    std::string replay_dir;
    std::string sim_dir;  // empty: no confusion matrix
    std::string out_dir;
    std::string credit;
    double al_h_m = 40.0;
    double al_v_m = 50.0;
    double al_3d_m = 50.0;
    // Stanford axis end; unless set, 60 m or 1.5 AL (rounded up), whichever is larger.
    bool stanford_range_set = false;
    double stanford_range_m = 60.0;  // <= 0: automatic
    double bin_m = 0.5;
    // epochs.csv-format files of other solvers (e.g. utrench-rtkpos output): their modes
    // join the accuracy table, the CDFs and the summary, not the integrity tables. Only
    // their rows at replay epoch times count; availability = those solved / replay epochs.
    std::vector<std::string> extra_epochs;
    std::vector<std::string> extra_notes;  // printed under the accuracy table (e.g. the settings)
};

// One protection level checked against the error component it bounds.
struct PlCheck {
    PlKind pl = PlKind::kHpl;
    ErrorComponent component = ErrorComponent::kHorizontal;
    double alert_limit_m = 0.0;
    long long epochs = 0;  // solved epochs with both values
    RegionCounts regions;
    // Shares of `epochs`; NaN when epochs == 0.
    // Bound failed (PE >= PL below AL, or PE > PL at/above AL): MI + HMI + unavailable MI.
    double mi_rate() const;
    double hmi_rate() const;        // HMI only
    double available_rate() const;  // PL < AL
    // The PL alone, over every solved epoch that has it (no truth needed): a replay of
    // real data without a reference still shows how large the bounds are.
    long long pl_epochs = 0;
    double pl50_m = 0.0, pl95_m = 0.0;
    double pl_below_al = 0.0;  // share of pl_epochs with PL < AL; NaN when pl_epochs == 0
};

struct ModeStats {
    std::string mode;
    long long epochs = 0;
    long long solved = 0;
    double availability = 0.0;  // solved / epochs
    long long with_truth = 0;   // solved epochs with err_h
    // Percentiles (table_io's percentile(): linear interpolation) of err_h / err_3d, in m.
    double h50, h68, h95, hmax, e3d50, e3d68, e3d95, e3dmax;
    long long fde_exclusions = 0;        // satellites excluded by the mode's FDE, over its solved epochs
    long long fde_epochs = 0;            // solved epochs with at least one such exclusion
    long long integrity_failed = 0;      // epochs with status integrity_failed
    std::vector<PlCheck> checks;  // hpl/h, vpl/v, utpl_h/h, utpl_v/v, utpl_3d/3d
    const PlCheck *check(PlKind k) const;
};

// Modes in report order: the four of the file contract first, then any others as found.
std::vector<std::string> modes_in(const std::vector<EpochRecord> &epochs);
ModeStats compute_mode_stats(const std::vector<EpochRecord> &epochs, const std::string &mode,
                             const ReportOptions &opt);

// Trench classification (rows) against ray-traced truth (columns), joined on (tow_s, sat).
struct ConfusionMatrix {
    static constexpr int kRows = 5;  // los, one, two, blocked, none
    static constexpr int kCols = 6;  // los, one, two, multi, diffracted, blocked
    static const char *row_name(int r);
    static const char *col_name(int c);
    std::array<std::array<long long, kCols>, kRows> count{};
    long long matched = 0;
    long long replay_only = 0;         // satellites.csv rows with no truth row
    long long truth_only_tracked = 0;  // tracked truth rows the replay never listed
    long long unknown_label = 0;       // rows with a path word outside the contract
    long long duplicate_keys = 0;      // repeated (tow_s, sat) in either file; first kept
    long long total() const;
    // Over rows with a trench answer (not "none"): exact agreement los/one/two/blocked.
    double agreement() const;
    // Trench says LOS while the truth is not LOS: the error that hurts positioning most.
    long long los_but_truth_nlos() const;
    long long nlos_but_truth_los() const;
};

// Columns needed: satellites: tow_s, sat, trench_path; truth: tow_s, sat, truth_path
// (and tracked, optional). Times are matched to the millisecond.
ConfusionMatrix confusion_matrix(const CsvTable &satellites, const CsvTable &sat_truth);

// Markdown pipe table with every column padded to one width, so it reads in a terminal
// as well as on GitHub. right_align[i] right-aligns column i (numbers).
std::string markdown_table(const std::vector<std::string> &header,
                           const std::vector<std::vector<std::string>> &rows,
                           const std::vector<bool> &right_align);

// Runs the whole report; progress and warnings go to `log`. Returns the number of
// warnings. Throws std::runtime_error on a fatal problem (missing epochs.csv, unwritable folder).
int run_report(const ReportOptions &opt, std::ostream &log);

}  // namespace ut_report
