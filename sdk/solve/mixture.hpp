// Averaging over the 3^n trench hypotheses (docs/trench-model.md section 3): the O(n) closed
// form under one shared linearisation, and the enumeration for when states change rows
// or weights. Pure functions on fixed-size matrices: no allocation, no I/O.
//
// Unknowns are padded to kMaxUnknowns (3 position + one clock per constellation): an
// unknown no row touches gets a unit diagonal, so every solve is one fixed-size
// factorisation, and its step and covariance come out as zero.
#pragma once

#include <cstdint>

#include <Eigen/Core>

#include "urbantrench/ut.h"

namespace ut::solve {

inline constexpr int kMaxSatellites = UT_MAX_SATELLITES;
inline constexpr int kMaxUnknowns = 3 + UT_NUM_CONSTELLATIONS;
inline constexpr int kNumStates = 4;  // LOS, one reflection, two reflections, blocked

using Vec = Eigen::Matrix<double, kMaxUnknowns, 1>;
using Mat = Eigen::Matrix<double, kMaxUnknowns, kMaxUnknowns>;

struct MixtureResult {
    Vec dx;                // mean step from the linearisation point
    Mat cov;               // total covariance of the mixture (law of total covariance)
    Mat wls_cov;           // (H^T W H)^-1 of the shared rows (closed form only)
    bool has_cov = false;  // cov and wls_cov were computed
    uint64_t hypotheses = 0;   // solved
    uint64_t evaluated = 0;    // enumeration: solved or found singular, at most kMaxHypothesesCeiling
    uint64_t row_updates = 0;  // enumeration: states added to partial hypotheses
    double mass_dropped = 0.0;
};

// Same rows and weights in every hypothesis; hypotheses differ by the corrections only.
struct SharedMixtureInput {
    int num_sats = 0;
    const Vec *rows = nullptr;          // design row per satellite
    const double *weight = nullptr;     // 1/m^2, the same in every hypothesis
    const double *noise_var = nullptr;  // m^2, the measurement noise of the row
    const double *prefit = nullptr;     // z - h(x0), m, before any trench correction
    const double (*prob)[kNumStates] = nullptr;
    const double (*mean)[kNumStates] = nullptr;  // correction (extra path) of each state, m
    const double (*var)[kNumStates] = nullptr;   // its variance within the state, m^2
};

// x = x0 + K (y - E[Delta]),  Cov = K diag(noise_var + Var Delta) K^T,  K = (H^T W H)^-1 H^T W.
// Returns false when the normal matrix is singular.
// want_cov false skips the covariance (the iterations before the last need only the step)
// unless the position step comes out below cov_if_step_below_m: the step that ends an
// iteration then gets its covariance from the same factorisation.
bool mixture_closed_form(const SharedMixtureInput &in, bool want_cov, MixtureResult *out,
                         double cov_if_step_below_m = -1.0);

// One state of one satellite for the enumeration: its own row, weight and prefit (the latter
// already net of the state's modelled correction).
struct StateRow {
    Vec row;
    double weight;  // 1/m^2
    double prefit;  // m
    double var;     // variance of the state's correction, m^2
    double prob;    // probability of the state, [0, 1]
};

// The enumeration's hard work bound per call, whatever max_hypotheses and prune_weight say:
// at most this many hypotheses are evaluated (solved, or found singular). 3^10 fits, so up
// to ten uncertain satellites of three states are enumerated in full. Every partial
// hypothesis the search extends leads to at least one retained one, so the row updates are
// at most kMaxSatellites per evaluated hypothesis: the whole call is bounded by
// kMaxHypothesesCeiling * (one 8-unknown factorisation + kMaxSatellites row updates).
inline constexpr uint64_t kMaxHypothesesCeiling = 65536;

struct EnumerationInput {
    int num_sats = 0;
    const StateRow (*states)[kNumStates] = nullptr;
    const double *noise_var = nullptr;
    double prune_weight = 0.0;    // drop hypotheses whose probability is below this
    uint64_t max_hypotheses = 0;  // and everything once this many (at most the ceiling) are evaluated
    struct EnumerationWorkspace *workspace = nullptr;  // null: one is allocated for the call
};

// The depth-first walk's partial sums, one level per branching satellite, kept out of the
// stack: on the stack they cost about 4 KB a level, 260 KB at 64 satellites (ut.h "Resources").
struct EnumerationWorkspace {
    Mat normal[kMaxSatellites + 1];
    Mat meat[kMaxSatellites + 1];
    Vec rhs[kMaxSatellites + 1];
};

// Every hypothesis h with non-zero probability: dx_h = N_h^-1 b_h,
// P_h = N_h^-1 [sum w^2 (noise_var + var) h h^T] N_h^-1; mean and total covariance over the
// retained hypotheses, their weights renormalised. States of probability 0 are skipped (not
// counted as dropped). A hypothesis is retained when its probability (the product of its
// states') is at least prune_weight; a subtree none of whose hypotheses can be is dropped
// whole, without visiting it. Returns false when no hypothesis could be solved.
bool mixture_enumerate(const EnumerationInput &in, MixtureResult *out);

}  // namespace ut::solve
