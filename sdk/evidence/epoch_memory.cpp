#include "evidence/epoch_memory.hpp"

#include <cmath>
#include <cstring>
#include <limits>

namespace ut::evidence {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void forget_satellites(EpochMemory *m) {
    for (auto &per_con : m->sats)
        for (SatMemory &s : per_con) s.time_s = kNaN;
    for (auto &per_con : m->carrier)
        for (CarrierMemory &c : per_con) c.time_s = kNaN;
    m->motion.valid = false;
}

void commit(const Cn0Settings &cn0, EpochMemory *m) {
    const EpochOffer &o = m->offer;
    forget(cn0, o.time_s, &m->cn0);
    bool added = false;
    double sa = 0.0, ca = 1.0;
    if (std::isfinite(o.street_az_rad)) sa = std::sin(o.street_az_rad), ca = std::cos(o.street_az_rad);
    for (int i = 0; i < o.num_sats; ++i) {
        const SatOffer &s = o.sats[i];
        if (s.los_judged) {
            add(cn0, s.constellation, s.el_rad, s.cn0_dbhz, &m->cn0);
            added = true;
        }
        if (s.prn < 0 || s.prn >= kMaxPrn) continue;
        // The filter runs whatever the street; a satellite without a carrier now stops it.
        CarrierMemory &cm = m->carrier[s.constellation][s.prn];
        if (s.has_carrier)
            cm = s.carrier;
        else
            cm.time_s = kNaN;
        SatMemory &mem = m->sats[s.constellation][s.prn];
        if (!s.has_prob || !std::isfinite(o.street_az_rad)) {
            mem.time_s = kNaN;
            continue;
        }
        mem.time_s = o.time_s;
        for (int st = 0; st < kNumStates; ++st) mem.prob[st] = s.prob[st];
        mem.street_sin_az = sa;
        mem.street_cos_az = ca;
    }
    if (added) refresh(cn0, &m->cn0);
    if (o.motion.valid) m->motion = o.motion;
    m->has_offer = false;
}

}  // namespace

void reset(const Cn0Settings &cn0, EpochMemory *m) {
    reset(cn0, &m->cn0);
    forget_satellites(m);
    m->has_offer = false;
    m->current_time_s = kNaN;
}

void begin_epoch(const Cn0Settings &cn0, double time_s, EpochMemory *m) {
    if (!std::isnan(m->current_time_s) && time_s < m->current_time_s) {
        reset(cn0, m);
    } else if (m->has_offer && time_s > m->offer.time_s) {
        commit(cn0, m);
    }
    m->current_time_s = time_s;
}

void offer(const EpochOffer &o, EpochMemory *m) {
    if (m->has_offer && m->offer.time_s == o.time_s && !(o.score > m->offer.score)) return;
    std::memcpy(&m->offer, &o, sizeof o);
    m->has_offer = true;
}

bool carrier_step(const CarrierSettings &c, const CarrierMemory &mem, double time_s, double rho_m,
                  double carrier_m, bool reset, CarrierMemory *next) {
    next->time_s = time_s;
    next->carrier_m = carrier_m;
    const double dt = time_s - mem.time_s;
    if (!reset && !std::isnan(mem.time_s) && dt > 0.0 && dt <= c.max_gap_s) {
        const double predicted = mem.smoothed_m + (carrier_m - mem.carrier_m);
        if (std::fabs(rho_m - predicted) <= c.slip_threshold_m) {
            const double cap = c.window_s / dt;
            next->count = mem.count + 1.0;
            const double n = next->count < cap ? next->count : (cap > 1.0 ? cap : 1.0);
            next->smoothed_m = rho_m / n + (1.0 - 1.0 / n) * predicted;
            return true;
        }
    }
    next->count = 1.0;
    next->smoothed_m = rho_m;
    return false;
}

const CarrierMemory *carrier_of(const EpochMemory &m, int constellation, int prn) {
    if (prn < 0 || prn >= kMaxPrn || constellation < 0 || constellation >= UT_NUM_CONSTELLATIONS) return nullptr;
    return &m.carrier[constellation][prn];
}

const MotionState *latest_motion(const EpochMemory &m) {
    if (m.has_offer && m.offer.motion.valid) return &m.offer.motion;
    return m.motion.valid ? &m.motion : nullptr;
}

bool carried(const PersistenceSettings &p, const EpochMemory &m, int constellation, int prn, double time_s,
             double street_az_rad, double prob[kNumStates], double *share) {
    if (!(p.weight > 0.0) || prn < 0 || prn >= kMaxPrn || !std::isfinite(street_az_rad)) return false;
    const SatMemory &mem = m.sats[constellation][prn];
    if (std::isnan(mem.time_s)) return false;
    const double dt = time_s - mem.time_s;
    if (!(dt > 0.0) || dt > p.max_gap_s) return false;
    // The same street or its continuation: axes within max_turn_rad, either direction.
    const double cross =
        std::sin(street_az_rad) * mem.street_cos_az - std::cos(street_az_rad) * mem.street_sin_az;
    if (std::fabs(cross) > std::sin(p.max_turn_rad)) return false;
    for (int st = 0; st < kNumStates; ++st) prob[st] = mem.prob[st];
    *share = p.weight * std::exp(-dt / p.time_constant_s);
    return true;
}

}  // namespace ut::evidence
