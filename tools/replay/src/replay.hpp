// The replay of a recorded drive: RINEX observations + broadcast navigation ->
// ut_epoch per observation epoch -> ut_solve() in the requested modes -> outputs.
#pragma once

#include <iosfwd>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "urbantrench/ut.h"
#include "ut/gnss/rinex_obs.hpp"
#include "ut/gnss/types.hpp"

namespace ut::replay {

// How each pseudorange is weighted.
enum class WeightModel {
    Sdk,     // the SDK's own model (elevation + C/N0, ut.h "Weights")
    Rtklib,  // RTKLIB 2.4.3 pntpos defaults (elevation only, plus ephemeris, code bias,
             // iono and tropo model variances), for like-for-like comparisons with rnx2rtkp
};

struct Options {
    std::string obs_path;
    std::vector<std::string> nav_paths;
    std::string map_path;                          // empty: no map
    std::string truth_path;                        // empty: no truth
    std::optional<ut::gnss::GpsTime> truth_start;  // point3 t = 0; default: the first epoch
    std::string out_dir;
    std::vector<int> modes;  // ut_mode values requested (standard is always computed)
    double elevation_mask_deg = 10.0;
    WeightModel weights = WeightModel::Sdk;
    std::string systems = "GRECJ";  // RINEX letters of the systems to use
    ut::gnss::ObsCodePriority priority = ut::gnss::ObsCodePriority::defaults();
    bool use_klobuchar = true;  // false: ignore the navigation headers' coefficients
    bool progress = true;       // a progress bar when stderr is a terminal
    bool quiet = false;
    // --set KEY=VALUE: numeric ut_solver_config fields by name (calibration runs).
    std::vector<std::pair<std::string, double>> solver_settings;
    bool street_tracking = true;  // weigh candidate arcs per epoch (street_tracker.hpp)
    // --cn0-offset-db: added to every C/N0 read, to replay a drive as a receiver whose
    // C/N0 levels sit elsewhere would have recorded it.
    double cn0_offset_db = 0.0;
    // --rough-fix: the solver's prediction (ut_solver_predict) or the last standard fix.
    bool predicted_rough_fix = true;
    // --no-doppler: the epochs carry no Doppler or carrier (ut_epoch.motion left empty).
    bool use_doppler = true;
    // --road-sigma-m: ut_solver_config.road_sigma_m; a drive is a vehicle's, so on by default
    // (docs/calibration.md step 10: 4 m, chosen on the first half of the Berlin drive).
    double road_sigma_m = 4.0;
};

// Applies one --set to a configuration; false (and a message in err) for an unknown
// field name.
bool apply_solver_setting(const std::string &key, double value, ut_solver_config *cfg, std::ostream &err);

// Parses the command line; returns nullopt and writes the reason to err on a bad one.
// *exit_now is set for --help (usage printed to out).
std::optional<Options> parse_command_line(int argc, char **argv, std::ostream &out, std::ostream &err,
                                          bool *exit_now);
std::string usage();

// Runs the whole replay. Returns the process exit code: 0 done, 1 inputs unusable
// (file missing, not RINEX, no epoch solved at all), 2 outputs not writable.
int run(const Options &options, std::ostream &out, std::ostream &err);

}  // namespace ut::replay
