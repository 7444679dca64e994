// A prediction over an area and a time window: every station (and lateral offset) at
// every epoch, summarised over the window per station, plus the full per-epoch series of
// one chosen station. Linear in stations x offsets x epochs; parallel over stations.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "predict.hpp"
#include "sky.hpp"
#include "stations.hpp"

namespace ut::predict {

enum Stat { kInView, kLos, kOne, kTwo, kBlocked, kHdop, kVdop, kPdop, kHpl, kUtplH, kNumStats };
const char *stat_name(int stat);  // "in_view", "los", ..., "utpl_h_m"
double stat_value(const EpochPrediction &p, int stat);

struct Summary {
    double median[kNumStats], p05[kNumStats], p95[kNumStats];
    double share_pdop_ok = 0.0;    // share of epochs with PDOP < the threshold
    double share_utpl_h_ok = 0.0;  // share of epochs with UTPL-H < the alert limit
    double share_hpl_ok = 0.0;     // share of epochs with HPL < the alert limit
};

// Summary of one station's epochs (brute-force order statistics; the reference for tests).
Summary summarise(const std::vector<EpochPrediction> &series, const PredictConfig &cfg);

struct RunOptions {
    std::vector<double> offsets_m{0.0};  // lateral offsets from the axis, positive to the left
    double ground_height_m = 0.0;        // ellipsoidal height of the road
    // Satellite az/el are taken at the centre of a grid cell of this size: a satellite
    // 20,000 km away moves by under 0.01 deg over 500 m. 0: at each station.
    double azel_cell_m = 500.0;
    int threads = 2;
    std::int64_t series_arc_id = -1;  // the station whose per-epoch series is kept
    int series_index = -1;
};

struct Unit {
    std::size_t station = 0;
    double offset_m = 0.0;
    bool valid = false;  // the offset is inside the trench
    Summary summary{};
};

struct RunResult {
    std::vector<Unit> units;  // station-major, then offsets
    std::vector<EpochPrediction> series;  // of the chosen station at offsets_m[0]
    std::size_t series_unit = SIZE_MAX;
    std::int64_t satellite_evaluations = 0;  // station x offset x epoch x satellite above the mask
    std::map<std::string, long> warnings;
};

// progress(done, total) is called from the calling thread about ten times a second.
RunResult run_prediction(const std::vector<Station> &stations, const std::vector<SkyEpoch> &sky,
                         const PredictConfig &cfg, const RunOptions &opt,
                         const std::function<void(std::size_t, std::size_t)> &progress = {});

}  // namespace ut::predict
