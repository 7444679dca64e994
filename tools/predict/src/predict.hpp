// utrench-predict core: what the trench model alone predicts at a station of a street for
// one sky (the satellites above the mask at one instant): counts per predicted path, DOP
// of the line-of-sight set, the open-sky HPL and the UTPL-H of a noise-only epoch.
//
// Only the SDK's public C API is used (ut_classify); the rest is textbook least squares
// written here, so that the predictions can be checked against ut_solve() in the tests.
// Angles in degrees at this interface (as the SDK's), radians inside.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "urbantrench/ut.h"

namespace ut::predict {

// One satellite of the sky seen from a station, above the elevation mask.
struct SkySat {
    ut_constellation constellation = UT_CONSTELLATION_GPS;
    double az_deg = 0.0;
    double el_deg = 0.0;
};

// The street at a station, as ut_map_match()/ut_map_candidates() report it.
struct StationStreet {
    ut_trench trench{};
    double street_azimuth_deg = 0.0;
    double lateral_offset_m = 0.0;  // where the antenna is, positive to the left
    double w_left_spread_m = 0.0, w_right_spread_m = 0.0;
};

struct PredictConfig {
    ut_solver_config solver = ut_solver_config_default();  // antenna height, mask, error model, k factors
    double alert_limit_m = 40.0;
    double pdop_threshold = 6.0;
};

// What one station sees at one instant. DOPs and protection levels are NaN when the set
// has fewer satellites than unknowns (3 + one clock per constellation) or is singular.
struct EpochPrediction {
    int in_view = 0;  // above the mask
    int los = 0, one_reflection = 0, two_reflections = 0, blocked = 0;
    double hdop = 0.0, vdop = 0.0, pdop = 0.0;  // of the LOS set, unit weights
    double hpl_m = 0.0;                         // standard mode: every satellite above the mask
    double utpl_h_m = 0.0;                      // probabilistic mode, noise-only epoch
    int status = 0;                             // ut_status of the first failed ut_classify, 0 if none
};

// DOP and HPL of a set of rows (ENU line-of-sight, constellation), weights 1/var.
struct Dop {
    double hdop = 0.0, vdop = 0.0, pdop = 0.0;
    double q_ee = 0.0, q_nn = 0.0, q_en = 0.0, q_uu = 0.0;  // position block of (G^T W G)^-1
    bool ok = false;
};
struct Row {
    double e = 0.0, n = 0.0, u = 0.0;  // unit vector from the antenna to the satellite, ENU
    int constellation = 0;
    double weight = 1.0;
};
Dop solve_dop(const Row *rows, std::size_t count);
// The larger semi-axis of the horizontal block: sqrt((ee+nn)/2 + sqrt(((ee-nn)/2)^2 + en^2)).
double horizontal_semi_axis(const Dop &d);

// The solver's weight model for a satellite without C/N0 (its variance in m^2).
double noise_variance_m2(const ut_solver_config &cfg, double el_deg);

// A satellite of a sky with the terms that do not depend on the station, computed once
// per sky and shared by every station under it (run_prediction), so that what is left per
// station and satellite is ut_classify and a few products.
struct PreparedSat {
    SkySat sat;
    double e = 0.0, n = 0.0, u = 0.0;  // unit vector from the antenna to the satellite, ENU
    double sin_az = 0.0, cos_az = 0.0, cos_el = 0.0;
    double var_noise_m2 = 0.0;  // noise_variance_m2() at its elevation
};

// The satellites predict_epoch takes (elevation at or above the mask, in (0, 90]) with their
// station-independent terms, in order; *out is cleared first.
void prepare_sky(const SkySat *sats, std::size_t count, const PredictConfig &cfg, std::vector<PreparedSat> *out);

// Predicts one epoch at one station. sats: the satellites of the sky (those below the mask
// are not counted).
EpochPrediction predict_epoch(const StationStreet &street, const SkySat *sats, std::size_t count,
                              const PredictConfig &cfg);
// The same from a prepared sky (prepare_sky with the same cfg): identical results.
EpochPrediction predict_epoch(const StationStreet &street, const PreparedSat *sats, std::size_t count,
                              const PredictConfig &cfg);

// Quantile of finite-or-infinite values by linear interpolation between order statistics
// (NaN counts as +infinity: an unavailable DOP is worse than any). values is reordered.
double quantile(std::vector<double> &values, double q);

}  // namespace ut::predict
