// The epoch solver's state (struct ut_solver, the opaque handle of ut.h) and the interfaces
// between its parts. Internal to sdk/solve: nothing outside the solver includes it.
//
// The parts, each a file of sdk/solve:
//   solver.cpp         the street's facade planes and each satellite's image geometry, the
//                      trench probabilities and their evidence, one epoch in order, the C API
//   config.cpp         the configuration's defaults and checks
//   epoch_input.cpp    the epoch's checks and each satellite's range, weight and clock
//   least_squares.cpp  the design rows and Gauss-Newton of every mode
//   modes.cpp          each mode with its integrity monitor, the enumeration, ut_solution
//   report.cpp         the per-satellite street report
//   across_epochs.cpp  what one epoch hands the next: evidence, velocity, motion
//   mixture.cpp        the hypothesis average (closed form and enumeration)
//   atmosphere.cpp     troposphere and ionosphere
#pragma once

#include <algorithm>
#include <cstddef>
#include <cmath>
#include <cstring>
#include <iterator>
#include <limits>
#include <new>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "core/abi.hpp"
#include "core/angles.hpp"
#include "core/geodesy.hpp"
#include "evidence/epoch_memory.hpp"
#include "integrity/fde.hpp"
#include "integrity/monitor.hpp"
#include "integrity/protection.hpp"
#include "integrity/statistics.hpp"
#include "map/map_data.hpp"
#include "solve/atmosphere.hpp"
#include "solve/mixture.hpp"
#include "trench/trench.hpp"
#include "urbantrench/ut.h"

namespace ut::solver {

using ut::solve::kMaxSatellites;
using ut::solve::kMaxUnknowns;
using ut::solve::kNumStates;
using ut::solve::Mat;
using ut::solve::Vec;
using Vec3 = Eigen::Vector3d;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kStateLos = 0, kStateOne = 1, kStateTwo = 2, kStateBlocked = 3;

// The facades as planes fixed in ECEF: the vertical planes parallel to the street axis
// at the reference point, n_left . p = c_left (left facade) and = c_right (right facade).
struct Street {
    ut_trench trench;
    double azimuth_rad;
    double sin_azimuth, cos_azimuth;
    Vec3 ref_ecef;
    Eigen::Matrix3d enu;  // rows: east, north, up at the reference point
    Vec3 left_normal;     // horizontal unit vector pointing to the left facade
    double c_left, c_right;
    double w_left_spread_m, w_right_spread_m, h_left_spread_m, h_right_spread_m;
    // The matched arc's openings (ut.h "Streets that meet") and the match's along-track position.
    ut::trench::Opening openings[UT_MAX_OPENINGS_PER_ARC];
    size_t num_openings;
    double along_track_m;
};

struct SatInput {
    bool usable;    // above the mask
    int clock_col;  // 3 + constellation
    Vec3 sat_ecef;
    double range_m;            // pseudorange less the modelled atmosphere
    double noise_var;          // m^2
    double el_rad;             // at the rough fix
    double cn0_dbhz;           // NaN when unknown
    bool cn0_evidence;         // cn0_weight holds the C/N0 likelihood
    double cn0_weight[4];      // per state, relative to the most likely state (max 1)
    double cn0_los_mean_dbhz;  // the reference the likelihood used
    double cn0_max_log_ratio;  // its cap, from the reference's confidence
    bool has_carried;          // carried holds the last epoch's probabilities
    double carried[4], carried_share;
    // Motion (ut_epoch.motion): the pseudorange rate, if given and plausible.
    bool has_rate;
    Vec3 sat_velocity;
    double rate_mps, rate_sigma_mps;
    // The carrier filter's state after this epoch, and whether the range uses it.
    bool has_carrier, smoothed;
    ut::evidence::CarrierMemory carrier;
};

// Geometry of one satellite at one iterate.
struct SatGeometry {
    Vec3 u_los, u_one, u_two;                // unit vectors receiver -> (image) satellite
    double range_los, extra_one, extra_two;  // m
    double sin_el, cos_el, sin_beta, cos_beta;
    bool on_right;
};

// What the trench says of one satellite at one iterate.
struct SatTrench {
    ut::trench::Geometry det;
    double prob[kNumStates];
    double var[kNumStates];
    double prior[kNumStates];        // prob before the residual evidence (geometry + C/N0)
    double geo_p0;                   // the geometric P0, before the floor
    double blended[kNumStates];      // the prior before the C/N0 (floor and persistence)
    double residual_ll[kNumStates];  // the last residual log-likelihoods (0 without them)
    double weight;                   // of the probabilistic row, 1/m^2
    // The residual likelihood's 1/v and log v per state, set at a mode's first iteration:
    // v moves with the iterate only through cos(el) and sin(beta), by parts per million.
    double residual_inv_var[kNumStates], residual_log_var[kNumStates];
};

struct ModeOutput {
    ut_status status;
    Vec x;
    Mat wls_cov;    // (H^T W H)^-1 of the mode's rows
    Mat total_cov;  // the mode's covariance (mixture total for the probabilistic mode)
    int iterations;
    int used;
    double log_likelihood;          // of the post-fit residuals (ut_solution.log_likelihood)
    double variance_factor;         // applied to total_cov (utpl_variance_factor)
    ut::integrity::Outcome fde;     // the monitor with the UTPL's priors (evidence in the trench modes)
    ut::integrity::Result uniform;  // the same rows with the uniform prior, for hpl/vpl
    bool fde_excluded[kMaxSatellites];
};

// A C caller may put any int in an enum field; reading such a value as the C++ enum is
// undefined, so the checks read the bytes as the int they are.
template <typename E>
int enum_value(const E &e) {
    static_assert(sizeof(E) == sizeof(int), "C enums are int-sized here");
    int v;
    std::memcpy(&v, &e, sizeof v);
    return v;
}

inline double sqr(double v) {
    return v * v;
}

inline bool finite(double v) {
    return std::isfinite(v);
}

enum class Kind { Standard, LosOnly, Corrected, Probabilistic };

// Geodetic coordinates of a point tens of metres from a known one, through the local
// frame: millimetre-accurate at street scale and far cheaper than a full inversion.
struct LocalFrame {
    ut::Geodetic origin;
    Vec3 origin_ecef;
    Eigen::Matrix3d enu;
    double meridian_radius_m, normal_radius_m;
};

}  // namespace ut::solver

struct ut_solver {
    ut_solver_config cfg;
    const ut_map *map;
    bool caller_memory;   // placed by ut_solver_create_in(): ut_solver_destroy frees nothing
    ut_epoch epoch_copy;  // an older caller's epoch, read into this version's layout
    ut::solve::EnumerationWorkspace enumeration_ws;  // the enumeration's partial sums (off the stack)
    // Per-epoch workspace.
    ut::solver::SatInput sats[ut::solve::kMaxSatellites];
    ut::solver::SatGeometry geo[ut::solve::kMaxSatellites];
    ut::solver::SatTrench trench[ut::solve::kMaxSatellites];
    ut::trench::Geometry det_state[ut::solve::kMaxSatellites];  // LOS-only / corrected classification
    ut::solve::Vec rows[ut::solve::kMaxSatellites];
    double weight[ut::solve::kMaxSatellites];
    double noise_var[ut::solve::kMaxSatellites];
    double prefit[ut::solve::kMaxSatellites];
    double prob[ut::solve::kMaxSatellites][ut::solve::kNumStates];
    double mean[ut::solve::kMaxSatellites][ut::solve::kNumStates];
    double var[ut::solve::kMaxSatellites][ut::solve::kNumStates];
    int row_sat[ut::solve::kMaxSatellites];
    ut::solve::StateRow states[ut::solve::kMaxSatellites][ut::solve::kNumStates];
    ut::solver::ModeOutput out[UT_NUM_MODES];
    // Integrity: the mode being solved's exclusions, its rows' post-fit residuals and fault
    // priors, the chi-square thresholds by degrees of freedom, the fault modes.
    bool *excluded;  // the current mode's ModeOutput::fde_excluded
    double post_residual[ut::solve::kMaxSatellites];
    double fault_prob[ut::solve::kMaxSatellites];
    double chi2_threshold[ut::solve::kMaxSatellites + 1];
    ut::integrity::Workspace monitor_ws;
    ut::solver::Street street;
    bool has_street;
    double lateral_var_m2;
    double tan_half_ramp_los, tan_half_ramp_reflection;  // tan of half the ramp widths
    int num_sats;
    uint64_t hypotheses;
    double mass_dropped;
    // Evidence carried across epochs (sdk/evidence).
    ut::evidence::Cn0Settings cn0_settings;
    ut::evidence::PersistenceSettings persistence;
    ut::evidence::CarrierSettings carrier_settings;
    ut::evidence::EpochMemory memory;
    ut::evidence::EpochOffer offer;  // this solve's, built in place
    double epoch_time_s;
};

namespace ut::solver {

// config.cpp: the configuration
ut_solver_config default_config();
bool config_valid(const ut_solver_config &c);

// epoch_input.cpp: the epoch as given
ut_status validate_epoch(const ut_solver_config &c, const ut_epoch &e);
int prepare_satellites(ut_solver &s, const ut_epoch &e);
Vec start_vector(const ut_epoch &e);

// solver.cpp: the street, the trench evidence, one epoch in order
Vec3 sagnac_rotated(const Vec3 &sat, const Vec3 &receiver);
void evaluate_geometry(const ut_solver &s, int i, const Vec3 &r, const Street *street, double offset,
                       SatGeometry *g);
double lateral_offset(const Street &st, const Vec3 &r);
double clamp_inside(const Street &st, double offset_m);
ut::trench::Geometry classify_at(const ut_solver &s, const SatGeometry &g, double offset_m);
ut::trench::Geometry classify_full(const ut_solver &s, const SatGeometry &g, double offset_m);
void apply_likelihood(const double loglik[kNumStates], double prob[kNumStates]);
void cn0_likelihood(const ut_solver &s, int constellation, SatInput *si);
void trench_probabilities(const ut_solver &s, const SatGeometry &g, double offset_m, const SatInput &si,
                          SatTrench *t);
void apply_residual_evidence(const ut_solver_config &c, double noise_var, double residual_m,
                             const double mean[kNumStates], bool refresh, SatTrench *t);
ut_path most_probable_path(const SatTrench &t);
void state_means(const ut_solver &s, const SatGeometry &g, double mean[kNumStates]);

// least_squares.cpp: the least-squares core
Vec make_row(const Vec3 &u, int clock_col);
ut_status gauss_newton(ut_solver &s, Kind kind, Vec x, double convergence_m, ModeOutput *out);

// modes.cpp: the modes with their integrity
bool in_street(const ut_solver &s, const Vec3 &r);
ut_status solve_mode(ut_solver &s, Kind kind, const Vec &x0, double convergence_m, ModeOutput *out,
                     bool reported = true);
ut_status enumerate_from(ut_solver &s, ModeOutput *out);
void nan_solution(ut_solution *sol, ut_status status);
void fill_solution(const ut_solver &s, const ModeOutput &m, ut_solution *sol);

// report.cpp: the per-satellite report
LocalFrame local_frame(const Vec3 &r);
ut::Geodetic nearby_geodetic(const LocalFrame &f, const Vec3 &p);
void report_satellites(ut_solver &s, const ut_epoch &e, const Vec3 &r, bool reuse_probabilistic,
                       ut_result *res);

// across_epochs.cpp: what one epoch hands the next
void prepare_evidence(ut_solver &s, const ut_epoch &e);
void build_offer(ut_solver &s, const ut_epoch &e, const ut_result &res);
void estimate_velocity(ut_solver &s, const Vec3 &r, ut_result *res);
void offer_motion(ut_solver &s, const ut_epoch &e, const ut_result &res);

}  // namespace ut::solver
