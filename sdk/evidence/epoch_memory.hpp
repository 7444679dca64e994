// What the solver carries from one epoch to the next (ut.h "Evidence carried across
// epochs"): the self-calibrating C/N0 reference and each satellite's last state
// probabilities. Causal and double-buffered: an epoch reads only what earlier epochs left,
// and what it leaves is written when the next epoch (a later time) arrives. Solving one
// epoch again (the same time, e.g. on another candidate street) reads the same state, and
// the solve whose probabilistic solution had the highest log-likelihood is the one kept.
// Fixed storage, no allocation.
#pragma once

#include "evidence/cn0_reference.hpp"
#include "urbantrench/ut.h"

namespace ut::evidence {

inline constexpr int kNumStates = 4;  // LOS, one reflection, two reflections, blocked
inline constexpr int kMaxPrn = 256;   // PRNs outside [0, 256) carry nothing across epochs

struct PersistenceSettings {
    double weight;           // share of the prior taken from the last epoch at dt = 0, [0, 1)
    double time_constant_s;  // that share decays as exp(-dt / time_constant_s)
    double max_gap_s;        // longer without the satellite: lost lock, start again
    double max_turn_rad;     // a street axis turning by more: another street, start again
};

struct SatMemory {
    double time_s;  // NaN: nothing remembered
    double prob[kNumStates];
    double street_sin_az, street_cos_az;  // the street axis it was seen in
};

// The Hatch filter of one satellite's code (ut.h "Motion and carrier smoothing").
struct CarrierMemory {
    double time_s;      // NaN: no filter running
    double smoothed_m;  // the smoothed code at time_s
    double carrier_m;   // the carrier range at time_s
    double count;       // epochs since the restart, the last one included
};

struct CarrierSettings {
    bool enabled;
    double window_s;        // the weight of a new code is 1 / min(count, window_s / dt)
    double slip_threshold_m;
    double max_gap_s;       // persistence_max_gap_s
};

// One satellite's filter step: from what the memory left (mem, may be stopped) to this
// epoch's state *next; returns whether the filter continued (false: restarted at rho).
bool carrier_step(const CarrierSettings &c, const CarrierMemory &mem, double time_s, double rho_m,
                  double carrier_m, bool reset, CarrierMemory *next);

// The solution a prediction starts from (ut_solver_predict), ECEF.
struct MotionState {
    bool valid;  // a report solution exists
    int mode;    // its ut_mode
    double time_s;
    int gps_week;
    double tow_s;
    double x[3];
    double cov[3][3];
    bool has_velocity;
    double v[3];
    double vcov[3][3];
};

// One satellite of an epoch, as the epoch offers it to the memory.
struct SatOffer {
    int constellation, prn;
    double el_rad, cn0_dbhz;
    bool los_judged;  // the geometry and the residuals (not the C/N0) agree it is LOS
    bool has_prob;
    double prob[kNumStates];
    bool has_carrier;  // carrier holds this epoch's filter state
    CarrierMemory carrier;
};

struct EpochOffer {
    double time_s;
    double score;  // the probabilistic log-likelihood; the best offer of an epoch is kept
    double street_az_rad;
    int num_sats;
    SatOffer sats[UT_MAX_SATELLITES];
    MotionState motion;
};

struct EpochMemory {
    Cn0Reference cn0;
    SatMemory sats[UT_NUM_CONSTELLATIONS][kMaxPrn];
    CarrierMemory carrier[UT_NUM_CONSTELLATIONS][kMaxPrn];
    MotionState motion;  // of the last committed epoch with a solution
    bool has_offer;
    EpochOffer offer;
    double current_time_s;  // the epoch being solved; NaN before any
};

void reset(const Cn0Settings &cn0, EpochMemory *m);

// Called once per ut_solve() before any evidence is read: a later time than the epoch being
// solved commits the best offer of that epoch; an earlier one starts again from nothing
// (a replay rewound). The same time changes nothing.
void begin_epoch(const Cn0Settings &cn0, double time_s, EpochMemory *m);

// Offers this solve's outcome for the epoch begun last; kept if it is the epoch's first or
// scores higher than the one kept.
void offer(const EpochOffer &o, EpochMemory *m);

// The last epoch's probabilities of a satellite and the share they take of its prior now,
// or false (nothing remembered, lock lost, another street).
bool carried(const PersistenceSettings &p, const EpochMemory &m, int constellation, int prn, double time_s,
             double street_az_rad, double prob[kNumStates], double *share);

// The carrier filter a satellite left, or nullptr (PRN outside [0, kMaxPrn)).
const CarrierMemory *carrier_of(const EpochMemory &m, int constellation, int prn);

// The newest solution to predict from: this epoch's kept offer if it has one, else the last
// committed one; nullptr when there is none.
const MotionState *latest_motion(const EpochMemory &m);

}  // namespace ut::evidence
