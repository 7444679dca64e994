// The simulator's files (contract in tools/README.md): obs.rnx (RINEX 3.03), truth.csv,
// sat_truth.csv, summary.json. Every file is written to a temporary name in the same
// folder and renamed, so a reader never sees half a file.
#pragma once

#include <string>
#include <vector>

#include "simulate.hpp"

namespace ut::sim {

// Throws std::runtime_error naming the file when it cannot be written.
void write_file_atomic(const std::string &path, const std::string &content);

// Calendar date/time of a GPST instant (no leap seconds: the GPS time scale itself).
void gps_to_calendar(const ut::gnss::GpsTime &t, int *year, int *month, int *day, int *hour, int *minute,
                     double *second);

std::string rinex_obs_text(const SimResult &r, const SimConfig &cfg);
std::string truth_csv_text(const SimResult &r);
std::string sat_truth_csv_text(const SimResult &r);

struct ErrorBand {
    std::string name;
    double lo_dbhz, hi_dbhz;
    long count = 0;
    double median_abs_m = 0.0, share_over_10 = 0.0;
};

struct SimStats {
    long epochs = 0;
    long observations = 0;  // satellite-epochs above the mask
    double share_los = 0, share_nlos = 0, share_diffracted = 0, share_blocked = 0;  // of observations
    long tracked = 0;
    double tracked_share_los = 0, tracked_share_nlos = 0, tracked_share_diffracted = 0;
    double tracked_share_scattered = 0;  // part of tracked_share_nlos
    double tracked_per_epoch_mean = 0, tracked_per_epoch_median = 0;
    double over10_per_epoch_median = 0;
    double share_over_10 = 0, share_over_30 = 0, share_over_100 = 0;  // |error| of tracked
    double median_abs_m = 0;
    std::vector<ErrorBand> bands;
};

SimStats compute_stats(const SimResult &r);
std::string summary_json_text(const SimResult &r, const SimConfig &cfg, const SimStats &s,
                              const std::string &inputs_json);

}  // namespace ut::sim
