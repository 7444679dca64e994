#include "evidence/cn0_reference.hpp"

#include <cmath>
#include <limits>

namespace ut::evidence {

namespace {

constexpr double kMaxDb = kNumBins * kBinDb;

double clamp_db(double v) {
    return v < 0.0 ? 0.0 : (v >= kMaxDb ? kMaxDb - 1e-9 : v);
}

// The q-quantile of a histogram (uniform within each bin) plus a point mass spike_mass at
// spike_dbhz: the shrinkage of the data towards the level one step up. Exact for the spike
// alone, so that no data means exactly the prior.
double quantile(const double *hist, double mass, double spike_dbhz, double spike_mass, double q) {
    const double v = clamp_db(spike_dbhz);
    if (!(mass > 0.0)) return v;
    const double target = q * (mass + spike_mass);
    const int spike_bin = static_cast<int>(v / kBinDb);
    double cum = 0.0;
    for (int k = 0; k < kNumBins; ++k) {
        const double lo = k * kBinDb, h = hist[k];
        const double density = h / kBinDb;
        if (k == spike_bin) {
            const double below = density * (v - lo);
            if (below > 0.0 && cum + below >= target) return lo + (target - cum) / density;
            cum += below;
            if (cum + spike_mass >= target) return v;
            cum += spike_mass;
            const double rest = h - below;
            if (rest > 0.0 && cum + rest >= target) return v + (target - cum) / density;
            cum += rest;
            continue;
        }
        if (h > 0.0 && cum + h >= target) return lo + (target - cum) / density;
        cum += h;
    }
    return kMaxDb;  // rounding left the target a hair above the total
}

}  // namespace

int band_of(double el_rad) {
    const double el_deg = el_rad * (180.0 / 3.14159265358979323846);
    int b = 0;
    while (b + 1 < kNumBands && el_deg >= kBandMinDeg[b + 1]) ++b;
    return b;
}

double zenith_equivalent(double cn0_dbhz, double el_rad, double rolloff_db) {
    const double se = std::sin(el_rad > 0.0 ? el_rad : 0.0);
    return cn0_dbhz + rolloff_db * (1.0 - se) * (1.0 - se);
}

void reset(const Cn0Settings &s, Cn0Reference *r) {
    for (int c = 0; c < UT_NUM_CONSTELLATIONS; ++c)
        for (int b = 0; b < kNumBands; ++b) {
            for (int k = 0; k < kNumBins; ++k) r->hist[c][b][k] = 0.0;
            r->mass[c][b] = 0.0;
        }
    r->last_time_s = std::numeric_limits<double>::quiet_NaN();
    refresh(s, r);
}

void forget(const Cn0Settings &s, double time_s, Cn0Reference *r) {
    if (std::isnan(r->last_time_s)) {
        r->last_time_s = time_s;
        return;
    }
    const double dt = time_s - r->last_time_s;
    if (!(dt > 0.0)) return;
    r->last_time_s = time_s;
    const double k = std::exp(-dt / s.time_constant_s);
    for (int c = 0; c < UT_NUM_CONSTELLATIONS; ++c)
        for (int b = 0; b < kNumBands; ++b) {
            if (r->mass[c][b] == 0.0) continue;
            for (int i = 0; i < kNumBins; ++i) r->hist[c][b][i] *= k;
            r->mass[c][b] *= k;
        }
}

void add(const Cn0Settings &s, int constellation, double el_rad, double cn0_dbhz, Cn0Reference *r) {
    if (constellation < 0 || constellation >= UT_NUM_CONSTELLATIONS || !std::isfinite(cn0_dbhz)) return;
    const int b = band_of(el_rad);
    const int k = static_cast<int>(clamp_db(zenith_equivalent(cn0_dbhz, el_rad, s.rolloff_db)) / kBinDb);
    r->hist[constellation][b][k] += 1.0;
    r->mass[constellation][b] += 1.0;
}

void refresh(const Cn0Settings &s, Cn0Reference *r) {
    const double w0 = s.prior_weight;
    double all[kNumBins] = {}, all_mass = 0.0;
    double con[UT_NUM_CONSTELLATIONS][kNumBins] = {}, con_mass[UT_NUM_CONSTELLATIONS] = {};
    for (int c = 0; c < UT_NUM_CONSTELLATIONS; ++c)
        for (int b = 0; b < kNumBands; ++b) {
            if (r->mass[c][b] == 0.0) continue;
            for (int k = 0; k < kNumBins; ++k) con[c][k] += r->hist[c][b][k];
            con_mass[c] += r->mass[c][b];
        }
    for (int c = 0; c < UT_NUM_CONSTELLATIONS; ++c) {
        if (con_mass[c] == 0.0) continue;
        for (int k = 0; k < kNumBins; ++k) all[k] += con[c][k];
        all_mass += con_mass[c];
    }
    const double all_level = quantile(all, all_mass, s.prior_zenith_dbhz, w0, s.quantile);
    const double all_conf = all_mass / (all_mass + w0);
    for (int c = 0; c < UT_NUM_CONSTELLATIONS; ++c) {
        const double con_level = quantile(con[c], con_mass[c], all_level, w0, s.quantile);
        const double con_conf = (con_mass[c] + w0 * all_conf) / (con_mass[c] + w0);
        for (int b = 0; b < kNumBands; ++b) {
            const double m = r->mass[c][b];
            r->level_dbhz[c][b] = quantile(r->hist[c][b], m, con_level, w0, s.quantile);
            r->confidence[c][b] = (m + w0 * con_conf) / (m + w0);
        }
    }
}

Cn0Level query(const Cn0Settings &s, const Cn0Reference &r, int constellation, double el_rad) {
    const int b = band_of(el_rad);
    const double se = std::sin(el_rad > 0.0 ? el_rad : 0.0);
    return {r.level_dbhz[constellation][b] - s.rolloff_db * (1.0 - se) * (1.0 - se),
            r.confidence[constellation][b]};
}

void export_profile(const Cn0Reference &r, ut_cn0_reference *out) {
    for (int b = 0; b < kNumBands; ++b) out->band_min_elevation_deg[b] = kBandMinDeg[b];
    for (int c = 0; c < UT_NUM_CONSTELLATIONS; ++c)
        for (int b = 0; b < kNumBands; ++b) {
            out->los_zenith_dbhz[c][b] = r.level_dbhz[c][b];
            out->weight[c][b] = r.mass[c][b];
            out->confidence[c][b] = r.confidence[c][b];
        }
}

bool profile_valid(const ut_cn0_reference &p) {
    for (int c = 0; c < UT_NUM_CONSTELLATIONS; ++c)
        for (int b = 0; b < kNumBands; ++b) {
            const double w = p.weight[c][b], v = p.los_zenith_dbhz[c][b];
            if (!std::isfinite(w) || w < 0.0 || w > 1e9) return false;
            if (w > 0.0 && !(std::isfinite(v) && v >= 0.0 && v < kMaxDb)) return false;
        }
    return true;
}

void seed(const Cn0Settings &s, const ut_cn0_reference &p, Cn0Reference *r) {
    const double t = r->last_time_s;
    reset(s, r);
    r->last_time_s = t;
    for (int c = 0; c < UT_NUM_CONSTELLATIONS; ++c)
        for (int b = 0; b < kNumBands; ++b) {
            const double w = p.weight[c][b];
            if (!(w > 0.0)) continue;
            const double v = clamp_db(p.los_zenith_dbhz[c][b]);
            const int k = static_cast<int>(v / kBinDb);
            r->hist[c][b][k] += w;
            r->mass[c][b] += w;
        }
    refresh(s, r);
}

}  // namespace ut::evidence
