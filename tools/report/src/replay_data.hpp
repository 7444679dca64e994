// The replay's epochs.csv (see tools/README.md) read into typed records, and the
// (error, PL) pairs the Stanford diagram and the report draw from them.
#pragma once

#include <string>
#include <vector>

#include "stanford.hpp"

namespace ut_report {

// Values the file leaves empty are NaN here.
struct EpochRecord {
    int gps_week = 0;
    double tow_s = 0.0;
    std::string mode;
    std::string status;
    double hpl_m, vpl_m, utpl_3d_m, utpl_h_m, utpl_v_m;
    double err_h_m, err_u_m, err_3d_m;
    int fde_excluded = 0;  // satellites the mode's FDE excluded (0 where the column is absent)
    bool solved() const { return status == "ok"; }
};

// An error or protection level beyond 10,000 km bounds nothing on Earth: a row carrying
// one (or a negative one) is dropped, not drawn.
constexpr double kMaxPlausibleM = 1.0e7;

// Rows load_epochs() dropped, by reason; `first` quotes the first of them.
struct EpochRejects {
    long long bad_mode = 0;   // empty, or not a name (letter first, then letters, digits, "-_.")
    long long bad_value = 0;  // a PL or error negative or above kMaxPlausibleM
    long long bad_time = 0;   // week outside 0..9999 or tow outside [0, 604800)
    std::string first;
    long long total() const { return bad_mode + bad_value + bad_time; }
    // "N rows dropped: ..." for a warning; "" when none was.
    std::string summary() const;
};

// True for a mode name a report can show: a letter, then letters, digits, '-', '_', '.'
// (40 characters at most).
bool valid_mode_name(const std::string &mode);

// Throws std::runtime_error naming the file when a required column is missing. Rows with
// an invalid mode, value or time are dropped and counted in *rejects (may be NULL).
std::vector<EpochRecord> load_epochs(const std::string &epochs_csv_path, EpochRejects *rejects = nullptr);

enum class ErrorComponent { kHorizontal, kVertical, k3d };
enum class PlKind { kHpl, kVpl, kUtplH, kUtplV, kUtpl3d };

// Parsers for the CLI words; return false for an unknown word.
bool parse_component(const std::string &word, ErrorComponent *out);
bool parse_pl_kind(const std::string &word, PlKind *out);
const char *component_word(ErrorComponent c);
const char *pl_column(PlKind k);  // the epochs.csv column name, e.g. "hpl_m"
const char *pl_word(PlKind k);    // the CLI word, e.g. "hpl"
// The PL that bounds a component by default: horizontal -> HPL, vertical -> VPL, 3D -> UTPL 3D.
PlKind default_pl(ErrorComponent c);
// Alert-limit defaults: 40 m horizontal, 50 m vertical, 50 m 3D.
double default_alert_limit_m(ErrorComponent c);

// Error magnitude of one component: err_h, |err_u|, err_3d. NaN when absent.
double component_error_m(const EpochRecord &e, ErrorComponent c);
double pl_value_m(const EpochRecord &e, PlKind k);

struct PairSelection {
    std::vector<ErrorPlPair> pairs;
    long long mode_epochs = 0;    // rows of the mode
    long long no_solution = 0;    // status != ok
    long long missing_value = 0;  // solved but the PL or the error is empty (no truth, no UTPL)
};
PairSelection select_pairs(const std::vector<EpochRecord> &epochs, const std::string &mode, ErrorComponent c,
                           PlKind k);

}  // namespace ut_report
