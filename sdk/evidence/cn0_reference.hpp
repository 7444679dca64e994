// The LOS C/N0 reference that calibrates itself (ut.h "Evidence carried across epochs").
//
// Receivers, antennas and car roofs differ by 10 dB or more, so the C/N0 a line-of-sight
// signal arrives with cannot be a constant of the configuration. The reference keeps, per
// constellation and elevation band, a histogram of the C/N0 of the satellites that the
// geometry and the residuals agree are LOS (never the C/N0 evidence itself, which would
// confirm whatever the reference already says), as its zenith equivalent
// cn0 + rolloff (1 - sin el)^2 so that bands can be pooled. The histograms forget with a
// time constant of minutes; the level of a band is a quantile of its histogram shrunk
// towards its constellation's, which is shrunk towards all constellations', which is
// shrunk towards the configured curve (a pseudo-mass of prior_weight at each step).
// Fixed storage, no allocation.
#pragma once

#include "urbantrench/ut.h"

namespace ut::evidence {

inline constexpr int kNumBands = UT_CN0_REF_NUM_BANDS;
inline constexpr int kNumBins = 160;  // zenith-equivalent C/N0 in [0, 80) dB-Hz
inline constexpr double kBinDb = 0.5;
// The lower edge of each band (deg); a band runs to the next one's edge, the last to 90.
inline constexpr double kBandMinDeg[kNumBands] = {0.0, 15.0, 25.0, 35.0, 50.0, 65.0};

struct Cn0Settings {
    double prior_zenith_dbhz;  // the configured curve: the level without data
    double rolloff_db;         // its loss at the horizon, (1 - sin el)^2 shape
    double prior_weight;       // pseudo-mass (satellite-epochs) of each shrinkage step, > 0
    double quantile;           // of the LOS histogram taken as the level, (0, 1)
    double time_constant_s;    // forgetting, > 0
};

struct Cn0Reference {
    double hist[UT_NUM_CONSTELLATIONS][kNumBands][kNumBins];
    double mass[UT_NUM_CONSTELLATIONS][kNumBands];  // sum of hist, after forgetting
    // The levels and confidences of the bands, recomputed after each update.
    double level_dbhz[UT_NUM_CONSTELLATIONS][kNumBands];
    double confidence[UT_NUM_CONSTELLATIONS][kNumBands];
    double last_time_s;  // of the last forgetting; NaN before any
};

int band_of(double el_rad);
double zenith_equivalent(double cn0_dbhz, double el_rad, double rolloff_db);

// Empty histograms, levels at the prior.
void reset(const Cn0Settings &s, Cn0Reference *r);
// Multiplies every histogram by exp(-(t - last) / time_constant); t earlier than the last
// forgetting changes nothing.
void forget(const Cn0Settings &s, double time_s, Cn0Reference *r);
// One LOS-judged observation (weight 1). Levels are stale until refresh().
void add(const Cn0Settings &s, int constellation, double el_rad, double cn0_dbhz, Cn0Reference *r);
void refresh(const Cn0Settings &s, Cn0Reference *r);

// The LOS C/N0 expected at this elevation, and how much data stands behind it, [0, 1).
struct Cn0Level {
    double los_mean_dbhz;
    double confidence;
};
Cn0Level query(const Cn0Settings &s, const Cn0Reference &r, int constellation, double el_rad);

// The public profile (ut_cn0_reference) out of and into the reference.
void export_profile(const Cn0Reference &r, ut_cn0_reference *out);
// Replaces the histograms by one spike per band at its level carrying its weight.
// The caller has checked the profile (profile_valid).
void seed(const Cn0Settings &s, const ut_cn0_reference &p, Cn0Reference *r);
bool profile_valid(const ut_cn0_reference &p);

}  // namespace ut::evidence
