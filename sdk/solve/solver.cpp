// The epoch solver behind ut_solve(): standard, LOS-only, corrected (image satellites) and
// probabilistic (hypothesis mixture) solutions, with their protection levels.
//
// Everything the epoch needs lives in the solver object, allocated once by
// ut_solver_create() (or placed in the caller's memory by ut_solver_create_in(), which
// allocates nothing at all); matrices are fixed-size Eigen types, so ut_solve() allocates
// nothing.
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
#include "solve/atmosphere.hpp"
#include "solve/mixture.hpp"
#include "trench/trench.hpp"
#include "urbantrench/ut.h"

namespace {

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
};

struct SatInput {
    bool usable;    // above the mask
    int clock_col;  // 3 + constellation
    Vec3 sat_ecef;
    double range_m;        // pseudorange less the modelled atmosphere
    double noise_var;      // m^2
    double el_rad;         // at the rough fix
    double cn0_dbhz;       // NaN when unknown
    bool cn0_evidence;     // cn0_weight holds the C/N0 likelihood
    double cn0_weight[4];  // per state, relative to the most likely state (max 1)
    double cn0_los_mean_dbhz;   // the reference the likelihood used
    double cn0_max_log_ratio;   // its cap, from the reference's confidence
    bool has_carried;           // carried holds the last epoch's probabilities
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
    double sin_el, cos_el, sin_beta;
    bool on_right;
};

// What the trench says of one satellite at one iterate.
struct SatTrench {
    ut::trench::Geometry det;
    double prob[kNumStates];
    double var[kNumStates];
    double prior[kNumStates];  // prob before the residual evidence (geometry + C/N0)
    double geo_p0;             // the geometric P0, before the floor
    double blended[kNumStates];      // the prior before the C/N0 (floor and persistence)
    double residual_ll[kNumStates];  // the last residual log-likelihoods (0 without them)
    double weight;             // of the probabilistic row, 1/m^2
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
    double log_likelihood;   // of the post-fit residuals (ut_solution.log_likelihood)
    double variance_factor;  // applied to total_cov (utpl_variance_factor)
    ut::integrity::Outcome fde;       // the monitor with the UTPL's priors (evidence in the trench modes)
    ut::integrity::Result uniform;    // the same rows with the uniform prior, for hpl/vpl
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

double sqr(double v) {
    return v * v;
}

bool finite(double v) {
    return std::isfinite(v);
}

ut_solver_config default_config() {
    ut_solver_config c;
    std::memset(&c, 0, sizeof c);
    c.struct_size = sizeof c;
    c.modes = UT_MODES_ALL;
    c.elevation_mask_deg = 5.0;
    c.sigma0_m = 2.0;
    c.min_weight_elevation_deg = 5.0;
    c.cn0_ref_dbhz = 45.0;
    c.cn0_max_penalty_db = 20.0;
    c.iono_sigma_m = 5.0;
    c.klobuchar_valid = 0;
    c.max_iterations = 20;
    c.convergence_m = 1e-4;
    c.reclassify_iterations = 3;
    c.antenna_height_m = 1.5;
    c.match_radius_m = 30.0;
    c.prob_form = UT_PROB_RAMP;
    c.ramp_width_los_deg = 4.0;
    c.ramp_width_reflection_deg = 4.0;
    c.cdf_min_sigma_deg = 0.5;
    c.lateral_sigma_m = 1.0;
    c.blocked_extra_path_mean_m = 34.7;  // docs/calibration.md: the real Berlin drive
    c.blocked_extra_path_sigma_m = 40.0;
    c.prob_deweight = 1;
    c.mixture = UT_MIXTURE_CLOSED_FORM;
    c.prune_weight = 1e-9;
    c.max_hypotheses = 200000;
    c.k_hpl = 6.18;
    c.k_vpl = 5.33;
    c.k_utpl = 6.18;
    c.street_azimuth_sigma_deg = 5.0;
    c.prior_floor = 0.15;
    c.cn0_evidence = 1;
    c.cn0_los_zenith_dbhz = 47.0;
    c.cn0_los_rolloff_db = 13.0;
    c.cn0_sigma_db = 3.0;
    c.cn0_reflection_loss_db = 9.0;
    c.residual_evidence = 1;
    c.residual_sigma_scale = 2.0;
    c.utpl_variance_factor = 1;
    c.cn0_reference_learned = 1;
    c.cn0_ref_prior_weight = 50.0;
    c.cn0_ref_quantile = 0.5;
    c.cn0_ref_time_constant_s = 120.0;
    c.cn0_ref_los_threshold = 0.8;
    c.cn0_prior_max_log_ratio = 1.0;
    c.persistence_weight = 0.5;
    c.persistence_time_constant_s = 2.0;
    c.persistence_max_gap_s = 1.5;
    c.persistence_max_turn_deg = 20.0;
    c.state_decision = UT_DECISION_EVIDENCE;
    c.integrity_monitoring = 1;
    c.max_exclusions = 4;
    c.false_alarm_prob = 1e-3;
    c.integrity_risk_h_prob = 1e-3;
    c.integrity_risk_v_prob = 1e-3;
    c.sat_fault_prob = 1e-3;
    c.nlos_fault_prob = 0.01;
    c.max_unmonitored_prob = 1e-4;
    c.velocity_estimation = 1;
    c.carrier_smoothing = 1;
    c.carrier_smoothing_window_s = 20.0;
    c.carrier_slip_threshold_m = 10.0;
    c.range_rate_sigma_mps = 0.2;
    c.prediction_accel_sigma_mps2 = 2.0;
    c.prediction_speed_sigma_mps = 15.0;
    return c;
}

bool config_valid(const ut_solver_config &c) {
    auto in = [](double v, double lo, double hi) { return finite(v) && v >= lo && v <= hi; };
    if (c.modes == 0 || c.modes > UT_MODES_ALL) return false;
    if (!in(c.elevation_mask_deg, 0.0, 90.0) || c.elevation_mask_deg >= 90.0) return false;
    if (!in(c.sigma0_m, 0.0, 1e6) || c.sigma0_m <= 0.0) return false;
    if (!in(c.min_weight_elevation_deg, 0.0, 90.0) || c.min_weight_elevation_deg <= 0.0) return false;
    if (!finite(c.cn0_ref_dbhz) || !in(c.cn0_max_penalty_db, 0.0, 60.0)) return false;
    if (!in(c.iono_sigma_m, 0.0, 1e3)) return false;
    if (c.klobuchar_valid)
        for (int k = 0; k < 4; ++k)
            if (!finite(c.klobuchar_alpha[k]) || !finite(c.klobuchar_beta[k])) return false;
    if (c.max_iterations < 1 || c.max_iterations > 100) return false;
    if (!in(c.convergence_m, 0.0, 10.0) || c.convergence_m <= 0.0) return false;
    if (c.reclassify_iterations < 0 || c.reclassify_iterations > 100) return false;
    if (!in(c.antenna_height_m, 0.0, 10.0)) return false;
    if (!in(c.match_radius_m, 0.0, 1e5) || c.match_radius_m <= 0.0) return false;
    if (enum_value(c.prob_form) != UT_PROB_RAMP && enum_value(c.prob_form) != UT_PROB_NORMAL_CDF)
        return false;
    if (!in(c.ramp_width_los_deg, 0.0, 90.0) || c.ramp_width_los_deg <= 0.0) return false;
    if (!in(c.ramp_width_reflection_deg, 0.0, 90.0) || c.ramp_width_reflection_deg <= 0.0) return false;
    if (!in(c.cdf_min_sigma_deg, 0.0, 90.0) || c.cdf_min_sigma_deg <= 0.0) return false;
    if (!in(c.lateral_sigma_m, 0.0, 1e3)) return false;
    if (!in(c.blocked_extra_path_mean_m, 0.0, 1e4)) return false;
    if (!in(c.blocked_extra_path_sigma_m, 0.0, 1e4) || c.blocked_extra_path_sigma_m <= 0.0) return false;
    if (enum_value(c.mixture) != UT_MIXTURE_CLOSED_FORM && enum_value(c.mixture) != UT_MIXTURE_ENUMERATION)
        return false;
    if (!in(c.prune_weight, 0.0, 1.0) || c.prune_weight >= 1.0) return false;
    if (c.max_hypotheses < 1) return false;
    if (!in(c.k_hpl, 0.0, 100.0) || c.k_hpl <= 0.0) return false;
    if (!in(c.k_vpl, 0.0, 100.0) || c.k_vpl <= 0.0) return false;
    if (!in(c.k_utpl, 0.0, 100.0) || c.k_utpl <= 0.0) return false;
    if (!in(c.street_azimuth_sigma_deg, 0.0, 180.0)) return false;
    if (!in(c.prior_floor, 0.0, 0.5) || c.prior_floor >= 0.5) return false;
    if (!finite(c.cn0_los_zenith_dbhz) || !in(c.cn0_los_rolloff_db, 0.0, 60.0)) return false;
    if (!in(c.cn0_sigma_db, 0.0, 60.0) || c.cn0_sigma_db <= 0.0) return false;
    if (!in(c.cn0_reflection_loss_db, 0.0, 60.0)) return false;
    if (!in(c.residual_sigma_scale, 1.0, 1e3)) return false;
    if (!in(c.cn0_ref_prior_weight, 0.0, 1e9) || c.cn0_ref_prior_weight <= 0.0) return false;
    if (!in(c.cn0_ref_quantile, 0.0, 1.0) || c.cn0_ref_quantile <= 0.0 || c.cn0_ref_quantile >= 1.0)
        return false;
    if (!in(c.cn0_ref_time_constant_s, 0.0, 1e9) || c.cn0_ref_time_constant_s <= 0.0) return false;
    if (!in(c.cn0_ref_los_threshold, 0.0, 1.0) || c.cn0_ref_los_threshold <= 0.0) return false;
    if (!in(c.cn0_prior_max_log_ratio, 0.0, 6.0)) return false;
    if (!in(c.persistence_weight, 0.0, 1.0) || c.persistence_weight >= 1.0) return false;
    if (!in(c.persistence_time_constant_s, 0.0, 1e9) || c.persistence_time_constant_s <= 0.0) return false;
    if (!in(c.persistence_max_gap_s, 0.0, 1e9) || c.persistence_max_gap_s <= 0.0) return false;
    if (!in(c.persistence_max_turn_deg, 0.0, 90.0) || c.persistence_max_turn_deg <= 0.0) return false;
    if (enum_value(c.state_decision) != UT_DECISION_EVIDENCE &&
        enum_value(c.state_decision) != UT_DECISION_GEOMETRY)
        return false;
    if (c.max_exclusions < 0 || c.max_exclusions > 8) return false;
    auto prob = [&](double v, double lo, double hi) { return in(v, lo, hi) && v > 0.0; };
    if (!prob(c.false_alarm_prob, 0.0, 0.1) || !prob(c.integrity_risk_h_prob, 0.0, 0.1) ||
        !prob(c.integrity_risk_v_prob, 0.0, 0.1) || !in(c.sat_fault_prob, 1e-9, 0.1) ||
        !in(c.nlos_fault_prob, 0.0, 0.5) || !prob(c.max_unmonitored_prob, 0.0, 0.1))
        return false;
    if (!in(c.carrier_smoothing_window_s, 0.0, 1e6) || c.carrier_smoothing_window_s <= 0.0) return false;
    if (!in(c.carrier_slip_threshold_m, 0.0, 1e6) || c.carrier_slip_threshold_m <= 0.0) return false;
    if (!in(c.range_rate_sigma_mps, 0.0, 1e3) || c.range_rate_sigma_mps <= 0.0) return false;
    if (!in(c.prediction_accel_sigma_mps2, 0.0, 1e3) || !in(c.prediction_speed_sigma_mps, 0.0, 1e4)) return false;
    return true;
}

// The satellite position at transmission, in the ECEF frame of the reception time: the
// Earth turned by omega * flight time meanwhile. Small-angle series (theta ~ 5e-6 rad),
// exact to far below a micrometre.
Vec3 sagnac_rotated(const Vec3 &sat, const Vec3 &receiver) {
    const double theta = ut::kEarthRotation_rad_s * (sat - receiver).norm() / ut::kSpeedOfLight_m_s;
    const double s = theta - theta * theta * theta / 6.0;
    const double c = 1.0 - 0.5 * theta * theta;
    return {c * sat.x() + s * sat.y(), -s * sat.x() + c * sat.y(), sat.z()};
}

Vec3 mirror(const Vec3 &p, const Vec3 &normal, double offset) {
    return p - 2.0 * (normal.dot(p) - offset) * normal;
}

double spread_or_zero(double v) {
    return (finite(v) && v > 0.0) ? v : 0.0;
}

Street make_street(const ut_match &m, double height_m) {
    Street s;
    s.trench = m.trench;
    s.azimuth_rad = m.street_azimuth_deg * ut::kRadPerDeg;
    const ut::Geodetic ref{m.matched_lat_deg * ut::kRadPerDeg, m.matched_lon_deg * ut::kRadPerDeg, height_m};
    s.ref_ecef = ut::geodetic_to_ecef(ref);
    s.enu = ut::ecef_to_enu_rotation(ref.lat_rad, ref.lon_rad);
    double sin_a = 0.0, cos_a = 0.0;
    ut::sincos_deg(m.street_azimuth_deg, &sin_a, &cos_a);
    // Street axis (east, north) = (sin a, cos a); its left normal is (-cos a, sin a).
    s.sin_azimuth = sin_a;
    s.cos_azimuth = cos_a;
    const Vec3 left_enu(-cos_a, sin_a, 0.0);
    s.left_normal = s.enu.transpose() * left_enu;
    const double base = s.left_normal.dot(s.ref_ecef);
    s.c_left = base + m.trench.w_left_m;
    s.c_right = base - m.trench.w_right_m;
    s.w_left_spread_m = spread_or_zero(m.w_left_spread_m);
    s.w_right_spread_m = spread_or_zero(m.w_right_spread_m);
    s.h_left_spread_m = spread_or_zero(m.h_left_spread_m);
    s.h_right_spread_m = spread_or_zero(m.h_right_spread_m);
    return s;
}

}  // namespace

struct ut_solver {
    ut_solver_config cfg;
    const ut_map *map;
    bool caller_memory;  // placed by ut_solver_create_in(): ut_solver_destroy frees nothing
    ut_epoch epoch_copy;  // an older caller's epoch, read into this version's layout
    ut::solve::EnumerationWorkspace enumeration_ws;  // the enumeration's partial sums (off the stack)
    // Per-epoch workspace.
    SatInput sats[kMaxSatellites];
    SatGeometry geo[kMaxSatellites];
    SatTrench trench[kMaxSatellites];
    ut::trench::Geometry det_state[kMaxSatellites];  // LOS-only / corrected classification
    Vec rows[kMaxSatellites];
    double weight[kMaxSatellites];
    double noise_var[kMaxSatellites];
    double prefit[kMaxSatellites];
    double prob[kMaxSatellites][kNumStates];
    double mean[kMaxSatellites][kNumStates];
    double var[kMaxSatellites][kNumStates];
    int row_sat[kMaxSatellites];
    ut::solve::StateRow states[kMaxSatellites][kNumStates];
    ModeOutput out[UT_NUM_MODES];
    // Integrity: the mode being solved's exclusions, its rows' post-fit residuals and fault
    // priors, the chi-square thresholds by degrees of freedom, the fault modes.
    bool *excluded;  // the current mode's ModeOutput::fde_excluded
    double post_residual[kMaxSatellites];
    double fault_prob[kMaxSatellites];
    double chi2_threshold[kMaxSatellites + 1];
    ut::integrity::Workspace monitor_ws;
    Street street;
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

namespace {

double clamp_inside(const Street &st, double offset_m);

// LOS and image geometry of satellite i seen from receiver r.
// offset: r's lateral offset from the street axis (lateral_offset), computed once per iterate.
void evaluate_geometry(const ut_solver &s, int i, const Vec3 &r, double offset, SatGeometry *g) {
    const Vec3 sat = sagnac_rotated(s.sats[i].sat_ecef, r);
    const Vec3 d = sat - r;
    g->range_los = d.norm();
    g->u_los = d / g->range_los;
    if (!s.has_street) return;
    const Street &st = s.street;
    const Vec3 u_enu = st.enu * g->u_los;
    g->sin_el = u_enu.z() > 0.0 ? u_enu.z() : 0.0;
    g->cos_el = std::sqrt(u_enu.x() * u_enu.x() + u_enu.y() * u_enu.y());  // a unit vector: no hypot
    const double sin_a = st.sin_azimuth, cos_a = st.cos_azimuth;
    // sin(az - alpha) from the horizontal components, without an atan2.
    g->sin_beta = g->cos_el > 0.0 ? (u_enu.x() * cos_a - u_enu.y() * sin_a) / g->cos_el : 0.0;
    if (u_enu.z() <= 0.0) g->cos_el = 1.0;
    g->on_right = g->u_los.dot(st.left_normal) < 0.0;
    // One reflection on the opposite facade; two: the opposite one, then the satellite side.
    const double c_opposite = g->on_right ? st.c_left : st.c_right;
    const double c_same = g->on_right ? st.c_right : st.c_left;
    const Vec3 image_one = mirror(sat, st.left_normal, c_opposite);
    const Vec3 image_two = mirror(image_one, st.left_normal, c_same);
    // An estimate outside the facades (a biased start) would put the receiver behind a
    // mirror and make extra paths negative: measure them from the nearest point inside.
    const Vec3 inside = r + (clamp_inside(st, offset) - offset) * st.left_normal;
    const Vec3 d0 = sat - inside, d1 = image_one - inside, d2 = image_two - inside;
    const double r0 = d0.norm(), r1 = d1.norm(), r2 = d2.norm();
    g->u_one = d1 / r1;
    g->u_two = d2 / r2;
    g->extra_one = r1 - r0;
    g->extra_two = r2 - r0;
    if (offset != clamp_inside(st, offset)) {
        // Clamped, the extra paths no longer move across the street; the rows must agree
        // with that, or Gauss-Newton chases a lateral gradient the model does not have:
        // the image-minus-direct part of each row keeps only its along-facade component.
        const Vec3 &n = st.left_normal;
        const Vec3 u0 = d0 / r0;
        const Vec3 du1 = g->u_one - u0, du2 = g->u_two - u0;
        g->u_one = g->u_los + (du1 - n * n.dot(du1));
        g->u_two = g->u_los + (du2 - n * n.dot(du2));
    }
}

double lateral_offset(const Street &st, const Vec3 &r) {
    return st.left_normal.dot(r - st.ref_ecef);
}

// The classifier needs the antenna strictly between the facades.
double clamp_inside(const Street &st, double offset_m) {
    const double lo = -st.trench.w_right_m + std::fmin(0.25, 0.1 * st.trench.w_right_m);
    const double hi = st.trench.w_left_m - std::fmin(0.25, 0.1 * st.trench.w_left_m);
    return offset_m < lo ? lo : (offset_m > hi ? hi : offset_m);
}

// The state alone (the boundary elevations are NaN): what the iterations need.
ut::trench::Geometry classify_at(const ut_solver &s, const SatGeometry &g, double offset_m) {
    return ut::trench::classify_state(s.street.trench, s.cfg.antenna_height_m,
                                      clamp_inside(s.street, offset_m), g.sin_beta, g.sin_el, g.cos_el);
}

// With el01 and el12, for the report.
ut::trench::Geometry classify_full(const ut_solver &s, const SatGeometry &g, double offset_m) {
    return ut::trench::classify(s.street.trench, s.cfg.antenna_height_m, clamp_inside(s.street, offset_m),
                                g.sin_beta, g.sin_el, g.cos_el);
}

// A boundary elevation atan2(rise, run) (rise >= 0, run > 0) against the satellite's: the
// cross and dot products of (cos el, sin el) and (run, rise), whose atan2 is el - boundary.
struct Boundary {
    double cross, dot;
};

Boundary boundary(const SatGeometry &g, double rise, double run) {
    return {g.sin_el * run - g.cos_el * rise, g.cos_el * run + g.sin_el * rise};
}

// clamp((el - boundary)/width + 1/2, 0, 1); the atan2 only inside the ramp.
double ramp(const Boundary &b, double width_rad, double tan_half_width) {
    if (b.cross >= tan_half_width * b.dot) return 1.0;
    if (-b.cross >= tan_half_width * b.dot) return 0.0;
    const double v = std::atan2(b.cross, b.dot) / width_rad + 0.5;
    return v < 0.0 ? 0.0 : (v > 1.0 ? 1.0 : v);
}

double normal_cdf(const Boundary &b, double sigma) {
    return 0.5 * std::erfc(-std::atan2(b.cross, b.dot) / (sigma * std::sqrt(2.0)));
}

// Log-likelihoods further than this below the best state's are held there: no single cue
// (a faded LOS signal, a residual the other satellites' errors made) may rule a state out.
constexpr double kMaxLogRatio = 6.0;

// prob *= exp(loglik), normalised, with loglik held within kMaxLogRatio of its maximum.
void apply_likelihood(const double loglik[kNumStates], double prob[kNumStates]) {
    double best = -std::numeric_limits<double>::infinity();
    for (int st = 0; st < kNumStates; ++st)
        if (prob[st] > 0.0 && loglik[st] > best) best = loglik[st];
    if (!finite(best)) return;
    double post[kNumStates], total = 0.0;
    for (int st = 0; st < kNumStates; ++st) {
        const double d = loglik[st] - best;  // the exponentials are most of the evidence's cost
        post[st] = !(prob[st] > 0.0) ? 0.0
                   : d == 0.0        ? prob[st]
                                     : prob[st] * std::exp(std::fmax(d, -kMaxLogRatio));
        total += post[st];
    }
    if (!(total > 0.0)) return;
    for (int st = 0; st < kNumStates; ++st) prob[st] = post[st] / total;
}

// The geometric prior is a model (facades missing from the map, a wrong arc, a lateral
// error), so it is squeezed away from certainty; NLOS mass with no modelled path goes to
// the BLOCKED (unknown path) state. A satellite behind a building stays there for seconds:
// the last epoch's probabilities take their share (persistence). Then the C/N0: NLOS
// signals arrive weaker. blended: the prior before the C/N0.
void apply_prior_and_cn0(const ut_solver_config &c, const SatInput &si, double prob[kNumStates],
                         double blended[kNumStates]) {
    const double f = c.prior_floor;
    if (f > 0.0) {
        const double p0 = prob[kStateLos];
        const double q0 = f + (1.0 - 2.0 * f) * p0;
        const double nlos = 1.0 - p0;
        if (nlos > 1e-12) {
            const double k = (1.0 - q0) / nlos;
            for (int st = 1; st < kNumStates; ++st) prob[st] *= k;
        } else {
            prob[kStateOne] = prob[kStateTwo] = 0.0;
            prob[kStateBlocked] = 1.0 - q0;
        }
        prob[kStateLos] = q0;
    }
    if (si.has_carried) {
        const double a = si.carried_share;
        for (int st = 0; st < kNumStates; ++st) prob[st] = (1.0 - a) * prob[st] + a * si.carried[st];
    }
    for (int st = 0; st < kNumStates; ++st) blended[st] = prob[st];
    if (!si.cn0_evidence) return;
    // apply_likelihood() on the epoch's cached likelihoods: the same clamp, no exponential.
    double best = 0.0;
    for (int st = 0; st < kNumStates; ++st)
        if (prob[st] > 0.0 && si.cn0_weight[st] > best) best = si.cn0_weight[st];
    if (!(best > 0.0)) return;
    const double floor = std::exp(-si.cn0_max_log_ratio);
    double total = 0.0;
    for (int st = 0; st < kNumStates; ++st) {
        if (!(prob[st] > 0.0)) {
            prob[st] = 0.0;
            continue;
        }
        prob[st] *= std::fmax(si.cn0_weight[st] / best, floor);
        total += prob[st];
    }
    for (int st = 0; st < kNumStates; ++st) prob[st] /= total;
}

// The C/N0 likelihood of each state, once per epoch at the rough fix's elevation (the
// iterate moves it by micro-radians), relative to the most likely state. The LOS mean is the
// learned reference (what this receiver gives a LOS signal, held no more confidently than
// the data behind it) or the fixed curve.
void cn0_likelihood(const ut_solver &s, int constellation, SatInput *si) {
    const ut_solver_config &c = s.cfg;
    const double se = std::sin(si->el_rad > 0.0 ? si->el_rad : 0.0);
    if (c.cn0_reference_learned) {
        const ut::evidence::Cn0Level ref =
            ut::evidence::query(s.cn0_settings, s.memory.cn0, constellation, si->el_rad);
        si->cn0_los_mean_dbhz = ref.los_mean_dbhz;
        si->cn0_max_log_ratio =
            c.cn0_prior_max_log_ratio + (kMaxLogRatio - c.cn0_prior_max_log_ratio) * ref.confidence;
    } else {
        si->cn0_los_mean_dbhz = c.cn0_los_zenith_dbhz - c.cn0_los_rolloff_db * sqr(1.0 - se);
        si->cn0_max_log_ratio = kMaxLogRatio;
    }
    si->cn0_evidence = c.cn0_evidence && !std::isnan(si->cn0_dbhz);
    if (!si->cn0_evidence) return;
    const double los_mean = si->cn0_los_mean_dbhz;
    const double bounces[kNumStates] = {0.0, 1.0, 2.0, 1.0};
    double ll[kNumStates], best = -std::numeric_limits<double>::infinity();
    for (int st = 0; st < kNumStates; ++st) {
        ll[st] =
            -0.5 * sqr((si->cn0_dbhz - (los_mean - bounces[st] * c.cn0_reflection_loss_db)) / c.cn0_sigma_db);
        best = std::fmax(best, ll[st]);
    }
    // Held above exp(-700) so that a ratio of two of them never divides by zero.
    for (int st = 0; st < kNumStates; ++st) si->cn0_weight[st] = std::exp(std::fmax(ll[st] - best, -700.0));
}

// P0..P_blocked, and the variance of each state's correction (trench-model.md section 3),
// the prior then updated by the C/N0 (apply_prior_and_cn0).
void trench_probabilities(const ut_solver &s, const SatGeometry &g, double offset_m, const SatInput &si,
                          SatTrench *t) {
    const ut_solver_config &c = s.cfg;
    const Street &st = s.street;
    t->det = classify_at(s, g, offset_m);
    const double a = std::fabs(g.sin_beta);
    const ut::trench::EffectiveTrench et =
        ut::trench::effective(st.trench, c.antenna_height_m, clamp_inside(st, offset_m), g.on_right);
    const double w_s = et.w_sat_side_m, w_o = et.w_opposite_m;
    const double h_s = et.h_sat_side_m, h_o = et.h_opposite_m;
    const double sw_s = g.on_right ? st.w_right_spread_m : st.w_left_spread_m;
    const double sw_o = g.on_right ? st.w_left_spread_m : st.w_right_spread_m;
    const double sh_s = g.on_right ? st.h_right_spread_m : st.h_left_spread_m;
    const double lat_var = s.lateral_var_m2;

    double s01 = 1.0, s12 = 1.0;
    if (h_s > 0.0 && a > 0.0) {
        // el01 = atan(H a / W_s'), el12 = atan(H a / (W_s' + 2 W_o')), never formed.
        const Boundary b01 = boundary(g, h_s * a, w_s), b12 = boundary(g, h_s * a, w_s + 2.0 * w_o);
        if (c.prob_form == UT_PROB_RAMP) {
            s01 = ramp(b01, c.ramp_width_los_deg * ut::kRadPerDeg, s.tan_half_ramp_los);
            s12 = ramp(b12, c.ramp_width_reflection_deg * ut::kRadPerDeg, s.tan_half_ramp_reflection);
        } else {
            // el01 = atan(H a / W_s'), el12 = atan(H a / (W_s' + 2 W_o')): first-order propagation
            // of the arc's spreads and of the lateral uncertainty (which moves W_s' and W_o'
            // in opposite directions, so D = W_s' + 2 W_o' moves by one lateral unit).
            const double floor_rad = c.cdf_min_sigma_deg * ut::kRadPerDeg;
            const double g01 = h_s * a / w_s;
            const double k01 = 1.0 / (1.0 + g01 * g01);
            const double var01 =
                sqr(k01 * a / w_s * sh_s) + sqr(k01 * h_s * a / (w_s * w_s)) * (sw_s * sw_s + lat_var);
            const double d = w_s + 2.0 * w_o;
            const double g12 = h_s * a / d;
            const double k12 = 1.0 / (1.0 + g12 * g12);
            const double var12 = sqr(k12 * a / d * sh_s) +
                                 sqr(k12 * h_s * a / (d * d)) * (sw_s * sw_s + 4.0 * sw_o * sw_o + lat_var);
            s01 = normal_cdf(b01, std::fmax(std::sqrt(var01), floor_rad));
            s12 = normal_cdf(b12, std::fmax(std::sqrt(var12), floor_rad));
        }
    }
    double p0 = s01, p1 = 0.0, p2 = 0.0, pb = 0.0;
    if (t->det.path == UT_PATH_BLOCKED) {
        pb = 1.0 - p0;
    } else {
        p2 = (1.0 - p0) * (1.0 - s12);
        p1 = 1.0 - p0 - p2;
        if (h_o <= 0.0) {  // no opposite facade to reflect on: the NLOS share is unmodelled
            pb = p1 + p2;
            p1 = p2 = 0.0;
        }
    }
    t->prob[kStateLos] = p0;
    t->prob[kStateOne] = p1 < 0.0 ? 0.0 : p1;
    t->prob[kStateTwo] = p2;
    t->prob[kStateBlocked] = pb;
    // d1 moves by 2 cos(el) a per metre of W_o'; d2 depends on W_o + W_s only.
    const double k = sqr(2.0 * g.cos_el * a);
    t->var[kStateLos] = 0.0;
    t->var[kStateOne] = k * (sw_o * sw_o + lat_var);
    t->var[kStateTwo] = k * (sw_o * sw_o + sw_s * sw_s);
    t->var[kStateBlocked] = sqr(c.blocked_extra_path_sigma_m);
    t->geo_p0 = p0;
    apply_prior_and_cn0(c, si, t->prob, t->blended);
    for (int q = 0; q < kNumStates; ++q) t->prior[q] = t->prob[q], t->residual_ll[q] = 0.0;
}

// How well each state explains the pseudorange at the current estimate: the residual
// less the state's correction, under the state's noise (widened by residual_sigma_scale,
// as the estimate itself carries the other satellites' errors).
// refresh: recompute the cached 1/v and log v (a mode's first iteration).
void apply_residual_evidence(const ut_solver_config &c, double noise_var, double residual_m,
                             const double mean[kNumStates], bool refresh, SatTrench *t) {
    if (refresh) {
        const double k2 = sqr(c.residual_sigma_scale);
        for (int st = 0; st < kNumStates; ++st) {
            const double v = k2 * (noise_var + t->var[st]);
            t->residual_inv_var[st] = 1.0 / v;
            t->residual_log_var[st] = std::log(v);
        }
    }
    double *ll = t->residual_ll;  // kept: the judgement without the C/N0 (offer_epoch)
    for (int st = 0; st < kNumStates; ++st)
        ll[st] = -0.5 * (sqr(residual_m - mean[st]) * t->residual_inv_var[st] + t->residual_log_var[st]);
    apply_likelihood(ll, t->prob);
}

// The state the evidence makes most probable, as a path (BLOCKED: excluded).
ut_path most_probable_path(const SatTrench &t) {
    int best = kStateLos;
    for (int st = 1; st < kNumStates; ++st)
        if (t.prob[st] > t.prob[best]) best = st;
    const ut_path paths[kNumStates] = {UT_PATH_LOS, UT_PATH_ONE_REFLECTION, UT_PATH_TWO_REFLECTIONS,
                                       UT_PATH_BLOCKED};
    return paths[best];
}

void state_means(const ut_solver &s, const SatGeometry &g, double mean[kNumStates]) {
    mean[kStateLos] = 0.0;
    mean[kStateOne] = g.extra_one;
    mean[kStateTwo] = g.extra_two;
    mean[kStateBlocked] = s.cfg.blocked_extra_path_mean_m;
}

Vec make_row(const Vec3 &u, int clock_col) {
    Vec h = Vec::Zero();
    h.head<3>() = -u;
    h(clock_col) = 1.0;
    return h;
}

enum class Kind { Standard, LosOnly, Corrected, Probabilistic };

int present_clocks(const ut_solver &s, int num_rows) {
    bool seen[UT_NUM_CONSTELLATIONS] = {false, false, false, false, false};
    int count = 0;
    for (int k = 0; k < num_rows; ++k) {
        const int c = s.sats[s.row_sat[k]].clock_col - 3;
        if (!seen[c]) seen[c] = true, ++count;
    }
    return count;
}

// With the states frozen the model has a kink at each facade: beyond it the image geometry
// is measured from the nearest point inside (evaluate_geometry). Where the least of the cost
// lies on the kink, Gauss-Newton from inside steps beyond the facade and from beyond steps
// back, forever. So a frozen-state step from inside to beyond a facade is solved again with
// the receiver held just inside that facade's limit (clamp_inside, less kHoldMarginM): an
// equality-constrained least squares, n . dr = b, by the normal equations' inverse P (the
// mixture's wls_cov): dx - P e (e^T P e)^-1 (e^T dx - b), e the left normal in the position
// unknowns. Held there, the next steps move along the facade only and the iteration ends on
// it. mix then carries the unconstrained covariance (the wider one). False when the step
// cannot be solved again.
bool hold_inside_facades(const Street &st, const Vec3 &r, const ut::solve::SharedMixtureInput &in,
                         ut::solve::MixtureResult *mix) {
    constexpr double kHoldMarginM = 1e-6;  // inside, so that the next iterate sees the inside model
    const double o0 = lateral_offset(st, r), o1 = lateral_offset(st, r + mix->dx.head<3>());
    const double limit = clamp_inside(st, o1);
    if (o0 != clamp_inside(st, o0) || o1 == limit) return true;
    if (!mix->has_cov && !ut::solve::mixture_closed_form(in, true, mix)) return false;
    const double target = limit + (o1 > limit ? -kHoldMarginM : kHoldMarginM);
    Vec e = Vec::Zero();
    e.head<3>() = st.left_normal;
    const Vec pe = mix->wls_cov * e;
    const double epe = e.dot(pe);
    if (!(epe > 0.0) || !std::isfinite(epe)) return false;
    mix->dx -= pe * ((e.dot(mix->dx) - (target - o0)) / epe);
    return mix->dx.allFinite();
}

// Iterated WLS for one mode from x. Rows are rebuilt at every iterate; the trench state
// follows the estimate for the first reclassify_iterations iterations, then is frozen.
// convergence_m: the step below which the iteration stops (the configuration's, or a looser
// one for a standard solve that is only a starting point).
ut_status gauss_newton(ut_solver &s, Kind kind, Vec x, double convergence_m, ModeOutput *out) {
    const ut_solver_config &c = s.cfg;
    out->iterations = 0;
    out->used = 0;
    // The probabilistic states follow the estimate for reclassify_iterations iterations; the
    // deterministic ones until they stop changing, at most twice as long (a state flipping
    // back and forth across a boundary is then frozen where it stands).
    const bool deterministic = kind == Kind::LosOnly || kind == Kind::Corrected;
    const int follow_limit = deterministic ? 2 * c.reclassify_iterations : c.reclassify_iterations;
    bool states_changed = true;
    for (int it = 0; it < c.max_iterations; ++it) {
        const Vec3 r = x.head<3>();
        const bool follow = it == 0 || (it < follow_limit && states_changed);
        bool changed_now = false;
        const double offset = s.has_street ? lateral_offset(s.street, r) : 0.0;
        int n = 0;
        for (int i = 0; i < s.num_sats; ++i) {
            const SatInput &si = s.sats[i];
            if (!si.usable || s.excluded[i]) continue;
            SatGeometry &g = s.geo[i];
            evaluate_geometry(s, i, r, offset, &g);
            const double clock = x(si.clock_col);
            Vec3 u = g.u_los;
            double predicted = g.range_los + clock;
            double w = 1.0 / si.noise_var;
            if (deterministic) {
                const ut_path before = it == 0 ? UT_PATH_LOS : s.det_state[i].path;  // read only when it > 0
                if (follow && c.state_decision == UT_DECISION_EVIDENCE) {
                    // The probabilistic mode's evidence, then its single most probable state.
                    SatTrench &t = s.trench[i];
                    double means[kNumStates];
                    state_means(s, g, means);
                    trench_probabilities(s, g, offset, si, &t);
                    if (c.residual_evidence)
                        apply_residual_evidence(c, si.noise_var, si.range_m - predicted, means, it == 0, &t);
                    s.det_state[i] = t.det;
                    s.det_state[i].path = most_probable_path(t);
                } else if (follow) {
                    s.det_state[i] = classify_at(s, g, offset);
                }
                const ut_path path = s.det_state[i].path;
                if (follow && (it == 0 || path != before)) changed_now = true;
                if (path == UT_PATH_BLOCKED || (kind == Kind::LosOnly && path != UT_PATH_LOS)) continue;
                if (path == UT_PATH_ONE_REFLECTION) u = g.u_one, predicted += g.extra_one;
                if (path == UT_PATH_TWO_REFLECTIONS) u = g.u_two, predicted += g.extra_two;
            }
            if (kind == Kind::Probabilistic) {
                SatTrench &t = s.trench[i];
                state_means(s, g, s.mean[n]);
                if (follow) {
                    trench_probabilities(s, g, offset, si, &t);
                    if (c.residual_evidence)
                        apply_residual_evidence(c, si.noise_var, si.range_m - predicted, s.mean[n], it == 0,
                                                &t);
                }
                double e = 0.0, e2 = 0.0;
                Vec3 mean_u = Vec3::Zero();
                const Vec3 *dirs[kNumStates] = {&g.u_los, &g.u_one, &g.u_two, &g.u_los};
                for (int st = 0; st < kNumStates; ++st) {
                    const double p = t.prob[st];
                    s.prob[n][st] = p;
                    s.var[n][st] = t.var[st];
                    if (p <= 0.0) continue;
                    mean_u += p * *dirs[st];
                    e += p * s.mean[n][st];
                    e2 += p * (t.var[st] + s.mean[n][st] * s.mean[n][st]);
                }
                u = mean_u;
                // The weight is frozen with the probabilities: weights that move with the
                // estimate would turn Gauss-Newton into a slowly contracting reweighting.
                if (follow)
                    t.weight = c.prob_deweight ? 1.0 / (si.noise_var + std::fmax(e2 - e * e, 0.0)) : w;
                w = t.weight;
            }
            s.row_sat[n] = i;
            s.rows[n] = make_row(u, si.clock_col);
            s.weight[n] = w;
            s.noise_var[n] = si.noise_var;
            s.prefit[n] = si.range_m - predicted;
            ++n;
        }
        out->used = n;
        if (follow && deterministic) states_changed = changed_now;
        if (n < 3 + present_clocks(s, n)) return UT_ERR_TOO_FEW_SATELLITES;
        ut::solve::SharedMixtureInput in;
        in.num_sats = n;
        in.rows = s.rows;
        in.weight = s.weight;
        in.noise_var = s.noise_var;
        in.prefit = s.prefit;
        if (kind == Kind::Probabilistic) {
            in.prob = s.prob;
            in.mean = s.mean;
            in.var = s.var;
        } else {
            // One certain state with no correction: the closed form reduces to plain WLS.
            for (int k = 0; k < n; ++k)
                for (int st = 0; st < kNumStates; ++st)
                    s.prob[k][st] = st == 0 ? 1.0 : 0.0, s.mean[k][st] = 0.0, s.var[k][st] = 0.0;
            in.prob = s.prob;
            in.mean = s.mean;
            in.var = s.var;
        }
        ut::solve::MixtureResult mix;
        // The last iteration that moves the states: from here the model is fixed and smooth,
        // so a Gauss-Newton step below kSettledStepM is already the answer; the step after it
        // would only take up the ranges' curvature, |dx|^2 / (2 * 1.9e7 m) < 3 micrometres.
        // Unless the step crosses a facade, where the image model changes.
        constexpr double kSettledStepM = 10.0;
        const bool last_follow =
            kind == Kind::Probabilistic && it == std::max(c.reclassify_iterations, 1) - 1;
        // The covariance only where the iteration stops, at the same linearisation.
        if (!ut::solve::mixture_closed_form(in, false, &mix, last_follow ? kSettledStepM : convergence_m))
            return UT_ERR_SINGULAR_GEOMETRY;
        out->iterations = it + 1;
        if (!mix.dx.allFinite()) return UT_ERR_NOT_CONVERGED;
        if (kind == Kind::Probabilistic && !follow && s.has_street &&
            !hold_inside_facades(s.street, r, in, &mix))
            return UT_ERR_SINGULAR_GEOMETRY;
        bool converged = mix.has_cov && mix.dx.head<3>().norm() < convergence_m;
        if (mix.has_cov && last_follow) {
            converged = true;
            if (s.has_street) {
                const double o0 = lateral_offset(s.street, r),
                             o1 = lateral_offset(s.street, r + mix.dx.head<3>());
                converged = (o0 == clamp_inside(s.street, o0)) == (o1 == clamp_inside(s.street, o1));
            }
        }
        if (!converged && mix.has_cov) mix.has_cov = false;  // another iteration follows
        x += mix.dx;
        if (converged) {
            out->x = x;
            out->wls_cov = mix.wls_cov;
            out->total_cov = mix.cov;
            // Post-fit residuals under the mode's own model: a mixture over the states (with
            // the priors, not the residual-updated probabilities) or a single Gaussian.
            double ll = 0.0, chi2 = 0.0;
            for (int k = 0; k < n; ++k) {
                const double res = s.prefit[k] - s.rows[k].dot(mix.dx);
                double expected = 0.0;
                for (int st = 0; st < kNumStates; ++st) expected += s.prob[k][st] * s.mean[k][st];
                s.post_residual[k] = res - expected;
                chi2 += s.weight[k] * sqr(res - expected);
                if (kind != Kind::Probabilistic) {
                    ll += -0.5 * sqr(res) / s.noise_var[k] - 0.5 * std::log(2.0 * ut::kPi * s.noise_var[k]);
                    continue;
                }
                const double *prior = s.trench[s.row_sat[k]].prior;
                double density = 0.0;
                for (int st = 0; st < kNumStates; ++st) {
                    if (prior[st] <= 0.0) continue;
                    const double v = s.noise_var[k] + s.var[k][st];
                    density += prior[st] * std::exp(-0.5 * sqr(res - s.mean[k][st]) / v) /
                               std::sqrt(2.0 * ut::kPi * v);
                }
                ll += std::log(std::fmax(density, 1e-300));
            }
            out->log_likelihood = ll;
            // Residuals larger than the weights say are evidence the model is too optimistic
            // for this epoch: the unit-variance estimate scales the UTPL covariance (never down).
            const int dof = n - 3 - present_clocks(s, n);
            out->variance_factor = 1.0;
            if (c.utpl_variance_factor && dof > 0) out->variance_factor = std::fmax(1.0, chi2 / dof);
            out->total_cov *= out->variance_factor;
            return UT_OK;
        }
    }
    return UT_ERR_NOT_CONVERGED;
}

// The prior probability of a fault on each row: a uniform one for what no model covers, and
// in the trench modes more where the evidence doubts the state the mode gave the satellite
// (LOS for the LOS-only and probabilistic rows, the decided state for the corrected ones).
void fault_priors(ut_solver &s, Kind kind, const Vec &x, int num_rows) {
    const ut_solver_config &c = s.cfg;
    const double offset = s.has_street ? lateral_offset(s.street, x.head<3>()) : 0.0;
    for (int k = 0; k < num_rows; ++k) {
        double p = c.sat_fault_prob;
        if (kind != Kind::Standard && s.has_street && c.nlos_fault_prob > 0.0) {
            const int i = s.row_sat[k];
            int state = kStateLos;
            double prior[kNumStates];
            if (kind == Kind::Probabilistic) {
                for (int q = 0; q < kNumStates; ++q) prior[q] = s.trench[i].prior[q];
            } else {
                SatTrench t;
                trench_probabilities(s, s.geo[i], offset, s.sats[i], &t);
                for (int q = 0; q < kNumStates; ++q) prior[q] = t.prior[q];
                const ut_path path = s.det_state[i].path;
                state = path == UT_PATH_ONE_REFLECTION ? kStateOne
                        : path == UT_PATH_TWO_REFLECTIONS ? kStateTwo
                                                          : kStateLos;
            }
            p += c.nlos_fault_prob * std::fmax(0.0, 1.0 - prior[state]);
        }
        s.fault_prob[k] = std::fmin(p, 0.5);
    }
}

ut::integrity::Settings monitor_settings(const ut_solver &s) {
    ut::integrity::Settings st;
    st.chi2_threshold = s.chi2_threshold;
    st.false_alarm_prob = s.cfg.false_alarm_prob;
    st.integrity_risk_h = s.cfg.integrity_risk_h_prob;
    st.integrity_risk_v = s.cfg.integrity_risk_v_prob;
    st.max_unmonitored_prob = s.cfg.max_unmonitored_prob;
    st.variance_factor = s.cfg.utpl_variance_factor != 0;
    return st;
}

// One mode as fault detection and exclusion sees it: every solve starts again from the
// mode's own starting point, without the satellites excluded so far.
class ModeProblem final : public ut::integrity::Problem {
public:
    ModeProblem(ut_solver &s, Kind kind, const Vec &x0, double convergence_m, ModeOutput *out)
        : s_(s), kind_(kind), x0_(x0), convergence_m_(convergence_m), out_(out) {}
    ut_status solve() override {
        const ut_status st = gauss_newton(s_, kind_, x0_, convergence_m_, out_);
        if (st == UT_OK) fault_priors(s_, kind_, out_->x, out_->used);
        return st;
    }
    ut::integrity::Rows rows() override {
        ut::integrity::Rows r;
        r.num_rows = out_->used;
        r.rows = s_.rows;
        r.weight = s_.weight;
        r.residual = s_.post_residual;
        r.fault_prob = s_.fault_prob;
        return r;
    }
    Eigen::Matrix3d enu() override {
        const ut::Geodetic g = ut::ecef_to_geodetic(out_->x.head<3>());
        return ut::ecef_to_enu_rotation(g.lat_rad, g.lon_rad);
    }
    void exclude_row(int row) override { out_->fde_excluded[s_.row_sat[row]] = true; }

private:
    ut_solver &s_;
    Kind kind_;
    Vec x0_;
    double convergence_m_;
    ModeOutput *out_;
};

// Whether r lies in the matched street: between its facades, or beyond one by no more than
// three of the lateral sigma the match carries (lateral_var_m2). A corrected solution that is
// not (one range fault on a reflected satellite can take it hundreds of metres off) is no
// start for the other trench modes: the street's trench says nothing there.
bool in_street(const ut_solver &s, const Vec3 &r) {
    const double offset = lateral_offset(s.street, r);
    return std::fabs(offset - clamp_inside(s.street, offset)) <= 3.0 * std::sqrt(s.lateral_var_m2);
}

// A mode's solution with its residual test, exclusions and protection levels.
// reported: false for the standard solution solved only as the others' start, which needs
// its exclusions but not its protection levels.
ut_status solve_mode(ut_solver &s, Kind kind, const Vec &x0, double convergence_m, ModeOutput *out,
                     bool reported = true) {
    for (int i = 0; i < kMaxSatellites; ++i) out->fde_excluded[i] = false;
    s.excluded = out->fde_excluded;
    if (!s.cfg.integrity_monitoring) {
        out->fde = ut::integrity::Outcome();
        out->uniform = ut::integrity::Result();
        return out->fde.status = gauss_newton(s, kind, x0, convergence_m, out);
    }
    ModeProblem problem(s, kind, x0, convergence_m, out);
    ut::integrity::Settings st = monitor_settings(s);
    st.levels = reported;
    out->fde = ut::integrity::solve_with_fde(problem, st, s.cfg.max_exclusions, &s.monitor_ws);
    if (out->fde.status != UT_OK) return out->fde.status;
    out->uniform = out->fde.monitor;
    if (kind != Kind::Standard && reported) {
        double uniform[kMaxSatellites];
        for (int k = 0; k < out->used; ++k) uniform[k] = s.cfg.sat_fault_prob;
        ut::integrity::Rows r = problem.rows();
        r.fault_prob = uniform;
        ut::integrity::protection_levels(r, st, &s.monitor_ws, &out->uniform, true);
    }
    return UT_OK;
}

// Every hypothesis with its own rows (image rows per state), one Gauss-Newton step from
// the closed-form solution, which is already within millimetres of each hypothesis' own
// linearisation point for the small corrections involved.
ut_status enumerate_from(ut_solver &s, ModeOutput *out) {
    const ut_solver_config &c = s.cfg;
    const Vec x = out->x;
    const Vec3 r = x.head<3>();
    const double offset = s.has_street ? lateral_offset(s.street, r) : 0.0;
    int n = 0;
    for (int i = 0; i < s.num_sats; ++i) {
        const SatInput &si = s.sats[i];
        if (!si.usable || s.excluded[i]) continue;
        SatGeometry &g = s.geo[i];
        evaluate_geometry(s, i, r, offset, &g);
        // The probabilities and weights the closed form froze, so that the two methods
        // differ only by the rows.
        const SatTrench &t = s.trench[i];
        double means[kNumStates];
        state_means(s, g, means);
        const double w = t.weight;
        const Vec3 *dirs[kNumStates] = {&g.u_los, &g.u_one, &g.u_two, &g.u_los};
        const double base = si.range_m - g.range_los - x(si.clock_col);
        for (int st = 0; st < kNumStates; ++st) {
            ut::solve::StateRow &row = s.states[n][st];
            row.row = make_row(*dirs[st], si.clock_col);
            row.weight = w;
            row.prefit = base - means[st];
            row.var = t.var[st];
            row.prob = t.prob[st];
        }
        s.noise_var[n] = si.noise_var;
        ++n;
    }
    ut::solve::EnumerationInput in;
    in.num_sats = n;
    in.states = s.states;
    in.noise_var = s.noise_var;
    in.prune_weight = c.prune_weight;
    in.max_hypotheses = c.max_hypotheses;
    in.workspace = &s.enumeration_ws;
    ut::solve::MixtureResult mix;
    if (!ut::solve::mixture_enumerate(in, &mix)) return UT_ERR_SINGULAR_GEOMETRY;
    out->x = x + mix.dx;
    out->total_cov = mix.cov * out->variance_factor;
    s.hypotheses = mix.hypotheses;
    s.mass_dropped = mix.mass_dropped;
    return UT_OK;
}

void nan_solution(ut_solution *sol, ut_status status) {
    sol->status = status;
    sol->ecef_m[0] = sol->ecef_m[1] = sol->ecef_m[2] = kNaN;
    sol->lat_deg = sol->lon_deg = sol->height_m = kNaN;
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) sol->cov_ecef_m2[a][b] = sol->cov_enu_m2[a][b] = kNaN;
    for (int k = 0; k < UT_NUM_CONSTELLATIONS; ++k) sol->clock_m[k] = kNaN;
    sol->num_used = 0;
    sol->iterations = 0;
    sol->hpl_m = sol->vpl_m = sol->utpl_3d_m = sol->utpl_h_m = sol->utpl_v_m = kNaN;
    sol->hpl_classic_m = sol->vpl_classic_m = kNaN;
    sol->log_likelihood = kNaN;
    std::memset(&sol->integrity, 0, sizeof sol->integrity);
    sol->integrity.test_statistic = sol->integrity.test_threshold = sol->integrity.variance_factor = kNaN;
    sol->integrity.p_unmonitored = kNaN;
}

void fill_integrity(const ut::integrity::Outcome &o, ut_integrity *in) {
    const ut::integrity::Result &r = o.monitor;
    in->test_run = r.test_run ? 1 : 0;
    in->test_passed = r.test_passed && !r.separation_detected ? 1 : 0;
    in->dof = r.dof;
    in->num_excluded = o.num_excluded;
    in->test_statistic = r.statistic;
    in->test_threshold = r.threshold;
    in->variance_factor = r.variance_factor;
    in->num_fault_modes = r.num_modes;
    in->separation_detected = r.separation_detected ? 1 : 0;
    in->p_unmonitored = r.p_unmonitored;
}

void fill_solution(const ut_solver &s, const ModeOutput &m, ut_solution *sol) {
    if (m.status != UT_OK) {
        nan_solution(sol, m.status);
        sol->iterations = m.iterations;
        return;
    }
    const Vec3 r = m.x.head<3>();
    const ut::Geodetic geo = ut::ecef_to_geodetic(r);
    if (!(std::fabs(geo.height_m) <= 1e5)) {
        nan_solution(sol, UT_ERR_POSITION_NOT_NEAR_EARTH);
        return;
    }
    if (!m.total_cov.allFinite() || !m.wls_cov.allFinite()) {
        nan_solution(sol, UT_ERR_COVARIANCE_NOT_FINITE);
        return;
    }
    sol->status = UT_OK;
    for (int a = 0; a < 3; ++a) sol->ecef_m[a] = r(a);
    sol->lat_deg = geo.lat_rad * ut::kDegPerRad;
    sol->lon_deg = geo.lon_rad * ut::kDegPerRad;
    sol->height_m = geo.height_m;
    const Eigen::Matrix3d rot = ut::ecef_to_enu_rotation(geo.lat_rad, geo.lon_rad);
    const Eigen::Matrix3d total = m.total_cov.topLeftCorner<3, 3>();
    const Eigen::Matrix3d total_enu = rot * total * rot.transpose();
    const Eigen::Matrix3d wls_enu = rot * m.wls_cov.topLeftCorner<3, 3>() * rot.transpose();
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b)
            sol->cov_ecef_m2[a][b] = total(a, b), sol->cov_enu_m2[a][b] = total_enu(a, b);
    // A clock no row touched is a padded unknown: zero variance.
    bool present[UT_NUM_CONSTELLATIONS];
    for (int k = 0; k < UT_NUM_CONSTELLATIONS; ++k) present[k] = m.total_cov(3 + k, 3 + k) > 0.0;
    for (int k = 0; k < UT_NUM_CONSTELLATIONS; ++k) sol->clock_m[k] = present[k] ? m.x(3 + k) : kNaN;
    sol->num_used = m.used;
    sol->iterations = m.iterations;
    sol->log_likelihood = m.log_likelihood;
    ut::integrity::standard_protection(wls_enu, s.cfg.k_hpl, s.cfg.k_vpl, &sol->hpl_classic_m,
                                       &sol->vpl_classic_m);
    double u3 = kNaN, uh = kNaN, uv = kNaN;
    ut::integrity::utpl(total_enu, s.cfg.k_utpl, &u3, &uh, &uv);
    fill_integrity(m.fde, &sol->integrity);
    if (!s.cfg.integrity_monitoring) {
        sol->integrity.test_run = 0;
        sol->integrity.test_statistic = sol->integrity.test_threshold = sol->integrity.p_unmonitored = kNaN;
        sol->integrity.variance_factor = m.variance_factor;
        sol->hpl_m = sol->hpl_classic_m;
        sol->vpl_m = sol->vpl_classic_m;
        sol->utpl_h_m = uh;
        sol->utpl_v_m = uv;
        sol->utpl_3d_m = u3;
        return;
    }
    const ut::integrity::Result &ev = m.fde.monitor;
    sol->hpl_m = m.uniform.hpl_m;
    sol->vpl_m = m.uniform.vpl_m;
    // The hypotheses' spread (the paper's UTPL) and the faults the mode does not model.
    sol->utpl_h_m = std::fmax(uh, ev.hpl_m);
    sol->utpl_v_m = std::fmax(uv, ev.vpl_m);
    sol->utpl_3d_m = std::fmax(u3, std::hypot(ev.hpl_m, ev.vpl_m));
    ut_status status = UT_OK;
    if (m.fde.failed)
        status = UT_ERR_INTEGRITY_FAILED;
    else if (!ev.test_run || !ev.pl_available || !m.uniform.pl_available)
        status = UT_ERR_INTEGRITY_UNAVAILABLE;
    const double pls[] = {sol->hpl_m, sol->vpl_m, sol->utpl_h_m, sol->utpl_v_m, sol->utpl_3d_m,
                          sol->hpl_classic_m, sol->vpl_classic_m};
    if (status == UT_OK)
        for (double v : pls)
            if (!(v > 0.0) || !std::isfinite(v)) status = UT_ERR_COVARIANCE_NOT_FINITE;
    if (status != UT_OK) {
        // The position stays for diagnosis; nothing bounds it.
        sol->status = status;
        sol->hpl_m = sol->vpl_m = sol->utpl_3d_m = sol->utpl_h_m = sol->utpl_v_m = kNaN;
    }
}

// The struct sizes of each version, oldest first (ut.h "Binary compatibility").
constexpr size_t kConfigVersions[] = {UT_SOLVER_CONFIG_SIZE_V1, UT_SOLVER_CONFIG_SIZE_V2};
constexpr size_t kEpochVersions[] = {UT_EPOCH_SIZE_V1, UT_EPOCH_SIZE_V2};
static_assert(kConfigVersions[std::size(kConfigVersions) - 1] == sizeof(ut_solver_config),
              "a new config field needs a new version size");
static_assert(kEpochVersions[std::size(kEpochVersions) - 1] == sizeof(ut_epoch),
              "a new epoch field needs a new version size");
static_assert(offsetof(ut_solver_config, velocity_estimation) == UT_SOLVER_CONFIG_SIZE_V1,
              "version 2 of the config starts where version 1 ended");
static_assert(offsetof(ut_epoch, motion) == UT_EPOCH_SIZE_V1, "version 2 of the epoch starts where version 1 ended");

ut_status validate_epoch(const ut_solver_config &c, const ut_epoch &e) {
    if (e.num_satellites > UT_MAX_SATELLITES) return UT_ERR_TOO_MANY_SATELLITES;
    if (!finite(e.rough_lat_deg) || !finite(e.rough_lon_deg) || !finite(e.rough_height_m) ||
        !finite(e.tow_s) || std::isinf(e.heading_deg))
        return UT_ERR_NOT_FINITE;
    for (size_t i = 0; i < e.num_satellites; ++i) {
        const ut_satellite_obs &o = e.sats[i];
        if (!finite(o.sat_ecef_m[0]) || !finite(o.sat_ecef_m[1]) || !finite(o.sat_ecef_m[2]) ||
            !finite(o.pseudorange_m) || std::isinf(o.sigma_m) || std::isinf(o.cn0_dbhz))
            return UT_ERR_NOT_FINITE;
        const ut_satellite_motion &m = e.motion[i];
        if ((m.flags & UT_MOTION_RANGE_RATE) &&
            (!finite(m.pseudorange_rate_mps) || !finite(m.sat_velocity_ecef_mps[0]) ||
             !finite(m.sat_velocity_ecef_mps[1]) || !finite(m.sat_velocity_ecef_mps[2])))
            return UT_ERR_NOT_FINITE;
        if ((m.flags & UT_MOTION_CARRIER) && !finite(m.carrier_range_m)) return UT_ERR_NOT_FINITE;
    }
    if (e.use_street_override) {
        const ut_match &m = e.street_override;
        const double v[] = {m.trench.w_left_m,    m.trench.w_right_m, m.trench.h_left_m, m.trench.h_right_m,
                            m.street_azimuth_deg, m.matched_lat_deg,  m.matched_lon_deg};
        for (double x : v)
            if (!finite(x)) return UT_ERR_NOT_FINITE;
    }
    if (e.rough_lat_deg < -90.0 || e.rough_lat_deg > 90.0) return UT_ERR_LATITUDE_OUT_OF_RANGE;
    if (std::fabs(e.rough_height_m) > 1e5) return UT_ERR_POSITION_NOT_NEAR_EARTH;
    if (e.gps_week < 0 || e.tow_s < 0.0 || e.tow_s >= 604800.0) return UT_ERR_TIME_OUT_OF_RANGE;
    for (size_t i = 0; i < e.num_satellites; ++i) {
        const int con = enum_value(e.sats[i].constellation);
        if (con < 0 || con >= UT_NUM_CONSTELLATIONS) return UT_ERR_UNKNOWN_CONSTELLATION;
    }
    for (size_t i = 0; i < e.num_satellites; ++i)
        if (!std::isnan(e.sats[i].sigma_m) && !(e.sats[i].sigma_m > 0.0)) return UT_ERR_SIGMA_NOT_POSITIVE;
    // Weights 1e16 apart already cost the normal matrix most of its digits.
    for (size_t i = 0; i < e.num_satellites; ++i)
        if (!std::isnan(e.sats[i].sigma_m) && (e.sats[i].sigma_m < 1e-3 || e.sats[i].sigma_m > 1e5))
            return UT_ERR_SIGMA_OUT_OF_RANGE;
    for (size_t i = 0; i < e.num_satellites; ++i) {
        const double radius_m =
            Vec3(e.sats[i].sat_ecef_m[0], e.sats[i].sat_ecef_m[1], e.sats[i].sat_ecef_m[2]).norm();
        if (radius_m < 1e7 || radius_m > 5e7) return UT_ERR_SATELLITE_NOT_IN_ORBIT;
    }
    for (size_t i = 0; i < e.num_satellites; ++i)
        for (size_t j = i + 1; j < e.num_satellites; ++j)
            if (e.sats[i].constellation == e.sats[j].constellation && e.sats[i].prn == e.sats[j].prn)
                return UT_ERR_DUPLICATE_SATELLITE;
    for (size_t i = 0; i < e.num_satellites; ++i)
        if (!ut::abi::all_zero(e.sats[i].reserved, sizeof e.sats[i].reserved)) return UT_ERR_STRUCT_VERSION;
    for (size_t i = 0; i < e.num_satellites; ++i) {
        const ut_satellite_motion &m = e.motion[i];
        if ((m.flags & ~UT_MOTION_FLAGS_ALL) != 0 || m.reserved0 != 0 ||
            !ut::abi::all_zero(m.reserved, sizeof m.reserved))
            return UT_ERR_STRUCT_VERSION;
    }
    if (e.use_street_override && !ut::abi::all_zero(e.street_override.reserved, sizeof e.street_override.reserved))
        return UT_ERR_STRUCT_VERSION;
    if (e.use_street_override) {
        const ut_trench &t = e.street_override.trench;
        if (!(t.w_left_m > 0.0) || !(t.w_right_m > 0.0)) return UT_ERR_WIDTH_NOT_POSITIVE;
        if (t.h_left_m < 0.0 || t.h_right_m < 0.0) return UT_ERR_HEIGHT_NEGATIVE;
        if (e.street_override.matched_lat_deg < -90.0 || e.street_override.matched_lat_deg > 90.0)
            return UT_ERR_LATITUDE_OUT_OF_RANGE;
    }
    if (e.num_satellites < 4) return UT_ERR_TOO_FEW_SATELLITES;
    (void)c;
    return UT_OK;
}

double klobuchar_scale(ut_constellation con) {
    // The broadcast model is for GPS L1; the delay scales with 1/f^2.
    switch (con) {
        case UT_CONSTELLATION_GLONASS:
            return sqr(1575.42 / 1602.0);
        case UT_CONSTELLATION_BEIDOU:
            return sqr(1575.42 / 1561.098);
        default:
            return 1.0;
    }
}

// Mask, weights and atmosphere at the rough fix. Returns the number above the mask.
int prepare_satellites(ut_solver &s, const ut_epoch &e) {
    const ut_solver_config &c = s.cfg;
    const ut::Geodetic rough{e.rough_lat_deg * ut::kRadPerDeg, e.rough_lon_deg * ut::kRadPerDeg,
                             e.rough_height_m};
    const Vec3 rough_ecef = ut::geodetic_to_ecef(rough);
    const double mask_rad = c.elevation_mask_deg * ut::kRadPerDeg;
    const double sin_floor = std::sin(c.min_weight_elevation_deg * ut::kRadPerDeg);
    int above = 0;
    s.num_sats = static_cast<int>(e.num_satellites);
    for (int i = 0; i < s.num_sats; ++i) {
        const ut_satellite_obs &o = e.sats[i];
        SatInput &si = s.sats[i];
        si.sat_ecef = Vec3(o.sat_ecef_m[0], o.sat_ecef_m[1], o.sat_ecef_m[2]);
        si.clock_col = 3 + static_cast<int>(o.constellation);
        const ut::AzEl ae = ut::azimuth_elevation(rough_ecef, rough, si.sat_ecef);
        si.el_rad = ae.elevation_rad;
        si.usable = ae.elevation_rad >= mask_rad && ae.elevation_rad > 0.0;
        if (si.usable) ++above;
        const double sin_el = std::fmax(std::sin(ae.elevation_rad), sin_floor);
        double var = 0.0;
        if (std::isnan(o.sigma_m)) {
            double penalty_db = std::isnan(o.cn0_dbhz) ? 0.0 : c.cn0_ref_dbhz - o.cn0_dbhz;
            penalty_db = penalty_db < 0.0
                             ? 0.0
                             : (penalty_db > c.cn0_max_penalty_db ? c.cn0_max_penalty_db : penalty_db);
            var = sqr(c.sigma0_m / sin_el) * std::pow(10.0, penalty_db / 10.0);
        } else {
            var = sqr(o.sigma_m);
        }
        double range = o.pseudorange_m;
        // Motion: the rate (implausible ones, beyond any satellite's, are not used) and the
        // carrier filter, which runs for every satellite with a carrier; its output replaces
        // the code of a satellite the last epoch judged LOS.
        const ut_satellite_motion &mo = e.motion[i];
        const Vec3 sat_v(mo.sat_velocity_ecef_mps[0], mo.sat_velocity_ecef_mps[1], mo.sat_velocity_ecef_mps[2]);
        si.has_rate = c.velocity_estimation && (mo.flags & UT_MOTION_RANGE_RATE) &&
                      std::fabs(mo.pseudorange_rate_mps) <= 1e5 && sat_v.norm() <= 1e5;
        si.sat_velocity = sat_v;
        si.rate_mps = mo.pseudorange_rate_mps;
        si.rate_sigma_mps = c.range_rate_sigma_mps * std::sqrt(var) / c.sigma0_m;
        si.has_carrier = si.smoothed = false;
        const int con = static_cast<int>(o.constellation);
        const ut::evidence::CarrierMemory *cm = ut::evidence::carrier_of(s.memory, con, o.prn);
        if (s.carrier_settings.enabled && (mo.flags & UT_MOTION_CARRIER) && cm != nullptr) {
            si.has_carrier = true;
            const bool continued =
                ut::evidence::carrier_step(s.carrier_settings, *cm, s.epoch_time_s, o.pseudorange_m,
                                           mo.carrier_range_m, (mo.flags & UT_MOTION_CARRIER_RESET) != 0,
                                           &si.carrier);
            const ut::evidence::SatMemory &sm = s.memory.sats[con][o.prn];
            const double dt = s.epoch_time_s - sm.time_s;
            if (continued && dt > 0.0 && dt <= c.persistence_max_gap_s && sm.prob[kStateLos] >= 0.5) {
                range = si.carrier.smoothed_m;
                si.smoothed = true;
            }
        }
        if (!o.tropo_corrected)
            range -= ut::solve::saastamoinen_delay_m(rough.lat_rad, rough.height_m, ae.elevation_rad);
        if (!o.iono_corrected) {
            if (c.klobuchar_valid) {
                range -=
                    klobuchar_scale(o.constellation) *
                    ut::solve::klobuchar_delay_m(c.klobuchar_alpha, c.klobuchar_beta, rough.lat_rad,
                                                 rough.lon_rad, ae.azimuth_rad, ae.elevation_rad, e.tow_s);
            } else {
                var += sqr(c.iono_sigma_m * ut::solve::iono_obliquity(std::fmax(ae.elevation_rad, 0.0)));
            }
        }
        si.range_m = range;
        si.noise_var = var;
        si.cn0_dbhz = o.cn0_dbhz;
        cn0_likelihood(s, static_cast<int>(o.constellation), &si);
    }
    return above;
}

Vec start_vector(const ut_epoch &e) {
    const ut::Geodetic rough{e.rough_lat_deg * ut::kRadPerDeg, e.rough_lon_deg * ut::kRadPerDeg,
                             e.rough_height_m};
    Vec x = Vec::Zero();
    x.head<3>() = ut::geodetic_to_ecef(rough);
    return x;
}

// Geodetic coordinates of a point tens of metres from a known one, through the local
// frame: millimetre-accurate at street scale and far cheaper than a full inversion.
struct LocalFrame {
    ut::Geodetic origin;
    Vec3 origin_ecef;
    Eigen::Matrix3d enu;
    double meridian_radius_m, normal_radius_m;
};

LocalFrame local_frame(const Vec3 &r) {
    LocalFrame f;
    f.origin = ut::ecef_to_geodetic(r);
    f.origin_ecef = r;
    f.enu = ut::ecef_to_enu_rotation(f.origin.lat_rad, f.origin.lon_rad);
    const double sl = std::sin(f.origin.lat_rad);
    const double w = std::sqrt(1.0 - ut::kWgs84E2 * sl * sl);
    f.normal_radius_m = ut::kWgs84A_m / w;
    f.meridian_radius_m = ut::kWgs84A_m * (1.0 - ut::kWgs84E2) / (w * w * w);
    return f;
}

ut::Geodetic nearby_geodetic(const LocalFrame &f, const Vec3 &p) {
    const Vec3 d = f.enu * (p - f.origin_ecef);
    const double h = f.origin.height_m;
    return {f.origin.lat_rad + d.y() / (f.meridian_radius_m + h),
            f.origin.lon_rad + d.x() / ((f.normal_radius_m + h) * std::cos(f.origin.lat_rad)),
            h + d.z() + (d.x() * d.x() + d.y() * d.y()) / (2.0 * f.normal_radius_m)};
}

ut_facade facade_of(const ut_solver &s, const SatGeometry &g, const Vec3 &r, const LocalFrame &frame,
                    ut_path path) {
    ut_facade f;
    f.valid = 0;
    f.lat_deg = f.lon_deg = f.height_m = f.azimuth_deg = kNaN;
    if (path != UT_PATH_ONE_REFLECTION && path != UT_PATH_TWO_REFLECTIONS) return f;
    const Street &st = s.street;
    // Traced back from the antenna, the last leg arrives along the apparent direction:
    // the mirrored one for one bounce (opposite facade), the direct one for two (same side).
    const bool last_on_left = (path == UT_PATH_ONE_REFLECTION) == g.on_right;
    const Vec3 dir = path == UT_PATH_ONE_REFLECTION ? g.u_one : g.u_two;
    const double plane = last_on_left ? st.c_left : st.c_right;
    const double along_normal = st.left_normal.dot(dir);
    if (along_normal == 0.0) return f;
    const double t = (plane - st.left_normal.dot(r)) / along_normal;
    const ut::Geodetic p = nearby_geodetic(frame, r + t * dir);
    f.valid = 1;
    f.lat_deg = p.lat_rad * ut::kDegPerRad;
    f.lon_deg = p.lon_rad * ut::kDegPerRad;
    f.height_m = p.height_m;
    // The left facade faces the street's right (azimuth + 90), the right one its left.
    f.azimuth_deg = ut::wrap_360_deg(st.azimuth_rad * ut::kDegPerRad + (last_on_left ? 90.0 : 270.0));
    return f;
}

// reuse_probabilistic: the probabilistic mode converged at r, so its last per-satellite
// geometry and trench state are those of r (to within the convergence step).
void report_satellites(ut_solver &s, const ut_epoch &e, const Vec3 &r, bool reuse_probabilistic,
                       ut_result *res) {
    const LocalFrame frame = local_frame(r);
    const double offset = s.has_street ? lateral_offset(s.street, r) : 0.0;
    for (int i = 0; i < s.num_sats; ++i) {
        ut_sat_result &sr = res->sats[i];
        const SatInput &si = s.sats[i];
        sr.constellation = e.sats[i].constellation;
        sr.prn = e.sats[i].prn;
        const Vec3 u_enu = frame.enu * (si.sat_ecef - r).normalized();
        sr.azimuth_deg = ut::wrap_360_deg(std::atan2(u_enu.x(), u_enu.y()) * ut::kDegPerRad);
        sr.elevation_deg = std::asin(u_enu.z() > 1.0 ? 1.0 : u_enu.z()) * ut::kDegPerRad;
        sr.sigma_m = std::sqrt(si.noise_var);
        sr.cn0_los_reference_dbhz = si.usable ? si.cn0_los_mean_dbhz : kNaN;
        sr.classification.path = UT_PATH_LOS;
        sr.classification.extra_path_m = kNaN;
        sr.classification.el_los_deg = sr.classification.el_one_reflection_deg = kNaN;
        sr.classification.reflecting_side = 0;
        sr.prob_los = sr.prob_one_reflection = sr.prob_two_reflections = sr.prob_blocked = kNaN;
        sr.expected_extra_path_m = sr.extra_path_sigma_m = kNaN;
        sr.reflecting_facade = facade_of(s, s.geo[i], r, frame, UT_PATH_LOS);
        if (!s.has_street) continue;
        SatGeometry g;
        SatTrench t;
        // A satellite the probabilistic FDE excluded kept the geometry of an earlier solve.
        if (reuse_probabilistic && si.usable && !s.out[UT_MODE_PROBABILISTIC].fde_excluded[i]) {
            g = s.geo[i];
            t = s.trench[i];
        } else {
            evaluate_geometry(s, i, r, offset, &g);
            trench_probabilities(s, g, offset, si, &t);
        }
        t.det = classify_full(s, g, offset);  // the deterministic state with el01 and el12
        sr.classification.path = t.det.path;
        sr.classification.extra_path_m = t.det.extra_path_m;
        sr.classification.el_los_deg = t.det.el_los_rad * ut::kDegPerRad;
        sr.classification.el_one_reflection_deg = t.det.el_one_reflection_rad * ut::kDegPerRad;
        sr.classification.reflecting_side = t.det.reflecting_side;
        sr.prob_los = t.prob[kStateLos];
        sr.prob_one_reflection = t.prob[kStateOne];
        sr.prob_two_reflections = t.prob[kStateTwo];
        sr.prob_blocked = t.prob[kStateBlocked];
        double means[kNumStates];
        state_means(s, g, means);
        double m1 = 0.0, m2 = 0.0;
        for (int st = 0; st < kNumStates; ++st)
            m1 += t.prob[st] * means[st], m2 += t.prob[st] * (t.var[st] + sqr(means[st]));
        sr.expected_extra_path_m = m1;
        sr.extra_path_sigma_m = std::sqrt(std::fmax(m2 - m1 * m1, 0.0));
        sr.reflecting_facade = facade_of(s, g, r, frame, t.det.path);
    }
}

// What each satellite carries from the last epoch, in the street chosen for this one.
void prepare_evidence(ut_solver &s, const ut_epoch &e) {
    for (int i = 0; i < s.num_sats; ++i) {
        SatInput &si = s.sats[i];
        si.has_carried =
            s.has_street && si.usable &&
            ut::evidence::carried(s.persistence, s.memory, static_cast<int>(e.sats[i].constellation),
                                  e.sats[i].prn, s.epoch_time_s, s.street.azimuth_rad, si.carried,
                                  &si.carried_share);
    }
}

// This solve's outcome for the memory: each satellite's probabilities without the C/N0
// (prior, persistence and residuals: what persistence carries), and whether geometry and
// residuals alone make it LOS (what the C/N0 reference learns from).
void build_offer(ut_solver &s, const ut_epoch &e, const ut_result &res) {
    const ut_solver_config &c = s.cfg;
    ut::evidence::EpochOffer &o = s.offer;
    const ut_solution &prob = res.solutions[UT_MODE_PROBABILISTIC];
    const bool solved =
        (c.modes & UT_MODE_BIT(UT_MODE_PROBABILISTIC)) && prob.status == UT_OK && s.has_street;
    o.time_s = s.epoch_time_s;
    o.score = solved && finite(prob.log_likelihood) ? prob.log_likelihood
                                                    : -std::numeric_limits<double>::infinity();
    o.street_az_rad = s.has_street ? s.street.azimuth_rad : kNaN;
    o.num_sats = s.num_sats;
    for (int i = 0; i < s.num_sats; ++i) {
        const SatInput &si = s.sats[i];
        ut::evidence::SatOffer &so = o.sats[i];
        so.constellation = static_cast<int>(e.sats[i].constellation);
        so.prn = e.sats[i].prn;
        so.el_rad = si.el_rad;
        so.cn0_dbhz = si.cn0_dbhz;
        so.los_judged = so.has_prob = false;
        so.has_carrier = si.has_carrier;
        so.carrier = si.carrier;
        if (!solved || !si.usable) continue;
        const SatTrench &t = s.trench[i];
        for (int st = 0; st < kNumStates; ++st) so.prob[st] = t.blended[st];
        apply_likelihood(t.residual_ll, so.prob);
        so.has_prob = true;
        so.los_judged = c.cn0_reference_learned && t.geo_p0 >= 0.5 &&
                        so.prob[kStateLos] >= c.cn0_ref_los_threshold && finite(si.cn0_dbhz);
    }
    o.motion.valid = false;
}

// The receiver velocity and clock drift from the pseudorange rates at the report position r
// (ut.h "Motion and carrier smoothing"): weighted least squares, rates of probably reflected
// signals weighted down, then at most three robust exclusions. Writes the result's velocity
// and the offer's motion.
void estimate_velocity(ut_solver &s, const Vec3 &r, ut_result *res) {
    using Mat4 = Eigen::Matrix4d;
    using Vec4 = Eigen::Vector4d;
    for (double &v : res->velocity_enu_mps) v = kNaN;
    res->velocity_sigma_h_mps = kNaN;
    const ut::evidence::EpochOffer &o = s.offer;
    Eigen::Matrix<double, 1, 4> rows[kMaxSatellites];
    double y[kMaxSatellites], w[kMaxSatellites];
    bool in[kMaxSatellites];
    int n = 0;
    for (int i = 0; i < s.num_sats; ++i) {
        const SatInput &si = s.sats[i];
        if (!si.usable || !si.has_rate) continue;
        const Vec3 sat = sagnac_rotated(si.sat_ecef, r);
        const Vec3 u = (sat - r).normalized();
        rows[n] << -u.x(), -u.y(), -u.z(), 1.0;
        y[n] = si.rate_mps - u.dot(si.sat_velocity);
        double sigma = si.rate_sigma_mps;
        if (o.sats[i].has_prob) sigma /= std::fmax(o.sats[i].prob[kStateLos], 0.05);
        w[n] = 1.0 / (sigma * sigma);
        in[n] = true;
        ++n;
    }
    int used = n;
    Vec4 sol = Vec4::Zero();
    Mat4 cov = Mat4::Zero();
    double factor = 1.0;
    for (int pass = 0; pass <= 3; ++pass) {
        if (used < 5) return;
        Mat4 normal = Mat4::Zero();
        Vec4 rhs = Vec4::Zero();
        for (int k = 0; k < n; ++k) {
            if (!in[k]) continue;
            normal.noalias() += w[k] * rows[k].transpose() * rows[k];
            rhs.noalias() += w[k] * y[k] * rows[k].transpose();
        }
        const Eigen::LDLT<Mat4> ldlt(normal);
        if (ldlt.info() != Eigen::Success || !(ldlt.rcond() > 1e-12)) return;
        sol = ldlt.solve(rhs);
        cov = ldlt.solve(Mat4::Identity());
        // w-tests (residual over its own sigma with the row's redundancy); the scale is what
        // the rows other than the worst say of the noise, so that a noisier receiver than
        // range_rate_sigma_mps widens the threshold itself while one fault does not.
        double chi2 = 0.0, worst_w2 = -1.0;
        int worst = -1, m = 0;
        for (int k = 0; k < n; ++k) {
            if (!in[k]) continue;
            ++m;
            const double res_k = y[k] - rows[k].dot(sol);
            chi2 += w[k] * res_k * res_k;
            const double h = w[k] * rows[k].dot(cov * rows[k].transpose());
            const double w2 = h < 1.0 - 1e-9 ? w[k] * res_k * res_k / (1.0 - h) : 0.0;
            if (w2 > worst_w2) worst_w2 = w2, worst = k;
        }
        factor = std::fmax(1.0, chi2 / (m - 4));
        if (pass == 3 || m < 6 || worst < 0) break;
        const double scale2 = std::fmax(1.0, (chi2 - worst_w2) / (m - 5));
        if (worst_w2 <= 16.0 * scale2) break;
        in[worst] = false;
        --used;
    }
    if (!sol.allFinite() || !cov.allFinite()) return;
    const LocalFrame frame = local_frame(r);
    const Vec3 v_ecef = sol.head<3>();
    const Eigen::Matrix3d v_cov = factor * cov.topLeftCorner<3, 3>();
    const Vec3 v_enu = frame.enu * v_ecef;
    const Eigen::Matrix3d v_cov_enu = frame.enu * v_cov * frame.enu.transpose();
    for (int k = 0; k < 3; ++k) res->velocity_enu_mps[k] = v_enu(k);
    res->velocity_sigma_h_mps = std::sqrt(std::fmax(v_cov_enu(0, 0) + v_cov_enu(1, 1), 0.0));
    ut::evidence::MotionState &ms = s.offer.motion;
    ms.has_velocity = true;
    for (int a = 0; a < 3; ++a) {
        ms.v[a] = v_ecef(a);
        for (int b = 0; b < 3; ++b) ms.vcov[a][b] = v_cov(a, b);
    }
}

// The report solution as the offer's motion state (velocity filled by estimate_velocity).
void offer_motion(ut_solver &s, const ut_epoch &e, const ut_result &res) {
    ut::evidence::MotionState &ms = s.offer.motion;
    ms.valid = false;
    ms.has_velocity = false;
    const ut_solution &sol = res.solutions[res.report_mode];
    if (!(s.cfg.modes & UT_MODE_BIT(res.report_mode)) || sol.status != UT_OK) return;
    ms.valid = true;
    ms.mode = static_cast<int>(res.report_mode);
    ms.time_s = s.epoch_time_s;
    ms.gps_week = e.gps_week;
    ms.tow_s = e.tow_s;
    for (int a = 0; a < 3; ++a) {
        ms.x[a] = sol.ecef_m[a];
        for (int b = 0; b < 3; ++b) ms.cov[a][b] = sol.cov_ecef_m2[a][b];
    }
}

ut_status solve_epoch(ut_solver &s, const ut_epoch &caller_epoch, ut_result *res) {
    const ut_solver_config &c = s.cfg;
    std::memset(static_cast<void *>(res), 0, sizeof *res);  // reserved fields and unused slots are zero
    res->gps_week = caller_epoch.gps_week;                 // in every epoch version
    res->tow_s = caller_epoch.tow_s;
    res->has_street = 0;
    res->street_from_override = 0;
    std::memset(&res->street, 0, sizeof res->street);
    res->street_azimuth_sigma_deg = c.street_azimuth_sigma_deg;
    res->report_mode = UT_MODE_STANDARD;
    res->num_satellites = 0;
    res->hypotheses_evaluated = 0;
    res->probability_mass_dropped = 0.0;
    for (double &v : res->velocity_enu_mps) v = kNaN;
    res->velocity_sigma_h_mps = kNaN;
    for (int m = 0; m < UT_NUM_MODES; ++m) nan_solution(&res->solutions[m], UT_ERR_INVALID_MODE);

    auto fail_all = [&](ut_status st) {
        for (int m = 0; m < UT_NUM_MODES; ++m)
            if (c.modes & UT_MODE_BIT(m)) nan_solution(&res->solutions[m], st);
        return st;
    };
    // An epoch of an older version is read into the solver's own copy, defaults for the rest.
    const ut_epoch *epoch = &caller_epoch;
    if (ut::abi::struct_size_of(&caller_epoch) != sizeof(ut_epoch)) {
        std::memset(static_cast<void *>(&s.epoch_copy), 0, sizeof s.epoch_copy);
        s.epoch_copy.heading_deg = kNaN;
        const ut_status v = ut::abi::read_versioned(caller_epoch, kEpochVersions, std::size(kEpochVersions),
                                                    &s.epoch_copy);
        if (v != UT_OK) return fail_all(v);
        epoch = &s.epoch_copy;
    }
    const ut_epoch &e = *epoch;
    const ut_status input = validate_epoch(c, e);
    if (input != UT_OK) return fail_all(input);
    res->num_satellites = e.num_satellites;
    s.epoch_time_s = e.gps_week * 604800.0 + e.tow_s;
    ut::evidence::begin_epoch(s.cn0_settings, s.epoch_time_s, &s.memory);
    const int above = prepare_satellites(s, e);
    for (int i = 0; i < s.num_sats; ++i) {
        res->sats[i].constellation = e.sats[i].constellation;
        res->sats[i].prn = e.sats[i].prn;
        for (int m = 0; m < UT_NUM_MODES; ++m)
            res->sats[i].use[m] = s.sats[i].usable ? UT_SAT_NOT_SOLVED : UT_SAT_EXCLUDED_BELOW_MASK;
    }
    if (above == 0) return fail_all(UT_ERR_ALL_BELOW_HORIZON);

    // The street, for the map-based modes.
    s.has_street = false;
    ut_status street_status = UT_OK;
    const unsigned map_modes =
        UT_MODE_BIT(UT_MODE_LOS_ONLY) | UT_MODE_BIT(UT_MODE_CORRECTED) | UT_MODE_BIT(UT_MODE_PROBABILISTIC);
    if (c.modes & map_modes) {
        if (e.use_street_override) {
            res->street = e.street_override;
            res->street_from_override = 1;
            s.has_street = true;
        } else if (s.map != nullptr) {
            ut_match m;
            const ut_status ms =
                ut_map_match(s.map, e.rough_lat_deg, e.rough_lon_deg, e.heading_deg, c.match_radius_m, &m);
            if (ms == UT_OK) {
                res->street = m;
                s.has_street = true;
            } else {
                street_status = ms == UT_ERR_MAP_NO_ARC_NEAR ? UT_ERR_MAP_MISMATCH : ms;
            }
        } else {
            street_status = UT_ERR_NO_MAP;
        }
        if (s.has_street) {
            s.street = make_street(res->street, e.rough_height_m);
            res->has_street = 1;
        }
    }
    prepare_evidence(s, e);

    // Standard first: it is the starting point of the others.
    const bool has_street_ok = s.has_street;
    s.has_street = false;
    ModeOutput &std_out = s.out[UT_MODE_STANDARD];
    // Not asked for, it is only the others' starting point, which their own iterations refine:
    // a step below kStartStepM leaves it within |step|^2 / range (< 1 mm) of the converged one.
    constexpr double kStartStepM = 100.0;
    const bool std_wanted = (c.modes & UT_MODE_BIT(UT_MODE_STANDARD)) != 0;
    std_out.status = solve_mode(s, Kind::Standard, start_vector(e), std_wanted ? c.convergence_m : kStartStepM,
                                &std_out, std_wanted);
    s.has_street = has_street_ok;
    const Vec start = std_out.status == UT_OK ? std_out.x : start_vector(e);
    s.lateral_var_m2 = sqr(c.lateral_sigma_m);
    if (std_out.status == UT_OK && s.has_street) {
        const Vec3 n = s.street.left_normal;
        s.lateral_var_m2 += n.dot(std_out.wls_cov.topLeftCorner<3, 3>() * n);
    }
    for (int i = 0; i < s.num_sats; ++i)
        if (s.sats[i].usable && std_out.status == UT_OK)
            res->sats[i].use[UT_MODE_STANDARD] = std_out.fde_excluded[i] ? UT_SAT_EXCLUDED_FDE : UT_SAT_USED;

    const Kind kinds[UT_NUM_MODES] = {Kind::Standard, Kind::LosOnly, Kind::Corrected, Kind::Probabilistic};
    s.hypotheses = 0;
    s.mass_dropped = 0.0;
    // Corrected from the standard solution; LOS-only from the corrected one (solved for it
    // when not asked for): from a fix the NLOS biased, LOS-only has no model to pull it back
    // and keeps the satellites that look LOS from there. Probabilistic from the corrected one
    // when it was solved (its few EM iterations start closer), else from the standard one.
    // Probabilistic last, as the per-satellite report reuses its state.
    const int trench_order[3] = {UT_MODE_CORRECTED, UT_MODE_LOS_ONLY, UT_MODE_PROBABILISTIC};
    bool corrected_ok = false, corrected_in_street = false;
    for (int m : trench_order) {
        ModeOutput &mo = s.out[m];
        mo.iterations = 0;
        mo.used = 0;
        const bool wanted = (c.modes & UT_MODE_BIT(m)) != 0;
        const bool los_start = m == UT_MODE_CORRECTED && (c.modes & UT_MODE_BIT(UT_MODE_LOS_ONLY)) != 0;
        if (!wanted && !los_start) continue;
        if (!s.has_street) {
            mo.status = street_status;
            continue;
        }
        const bool from_corrected =
            m == UT_MODE_LOS_ONLY ? corrected_ok : (m == UT_MODE_PROBABILISTIC && corrected_in_street);
        const Vec &x0 = from_corrected ? s.out[UT_MODE_CORRECTED].x : start;
        mo.status = solve_mode(s, kinds[m], x0, c.convergence_m, &mo, wanted);
        if (m == UT_MODE_CORRECTED) {
            corrected_ok = mo.status == UT_OK;
            corrected_in_street = corrected_ok && in_street(s, mo.x.head<3>());
        }
        if (!wanted) continue;
        if (mo.status == UT_OK && kinds[m] == Kind::Probabilistic && c.mixture == UT_MIXTURE_ENUMERATION)
            mo.status = enumerate_from(s, &mo);
        if (mo.status != UT_OK) continue;
        for (int i = 0; i < s.num_sats; ++i) {
            if (!s.sats[i].usable) continue;
            ut_sat_use use = UT_SAT_USED_MIXTURE;
            if (mo.fde_excluded[i]) {
                res->sats[i].use[m] = UT_SAT_EXCLUDED_FDE;
                continue;
            }
            if (kinds[m] != Kind::Probabilistic) {
                const ut_path p = s.det_state[i].path;
                if (p == UT_PATH_BLOCKED)
                    use = UT_SAT_EXCLUDED_BLOCKED;
                else if (p == UT_PATH_LOS)
                    use = UT_SAT_USED;
                else
                    use = kinds[m] == Kind::LosOnly ? UT_SAT_EXCLUDED_REFLECTED : UT_SAT_USED_IMAGE;
            }
            res->sats[i].use[m] = use;
        }
    }
    res->hypotheses_evaluated = s.hypotheses;
    res->probability_mass_dropped = s.mass_dropped;

    ut_status first_failure = UT_OK;
    for (int m = 0; m < UT_NUM_MODES; ++m) {
        if (!(c.modes & UT_MODE_BIT(m))) continue;
        fill_solution(s, s.out[m], &res->solutions[m]);
        if (res->solutions[m].status != UT_OK && first_failure == UT_OK)
            first_failure = res->solutions[m].status;
    }
    if (!(c.modes & UT_MODE_BIT(UT_MODE_STANDARD))) {
        for (int i = 0; i < s.num_sats; ++i)
            if (res->sats[i].use[UT_MODE_STANDARD] == UT_SAT_USED)
                res->sats[i].use[UT_MODE_STANDARD] = UT_SAT_NOT_SOLVED;
    }

    // Per-satellite street quantities at the most informed solution available.
    const ut_mode order[UT_NUM_MODES] = {UT_MODE_PROBABILISTIC, UT_MODE_CORRECTED, UT_MODE_LOS_ONLY,
                                         UT_MODE_STANDARD};
    Vec3 report = start_vector(e).head<3>();
    res->report_mode = UT_MODE_STANDARD;
    for (ut_mode m : order) {
        if ((c.modes & UT_MODE_BIT(m)) && res->solutions[m].status == UT_OK) {
            report = s.out[m].x.head<3>();
            res->report_mode = m;
            break;
        }
    }
    const bool reuse = res->report_mode == UT_MODE_PROBABILISTIC && c.mixture == UT_MIXTURE_CLOSED_FORM;
    build_offer(s, e, *res);
    offer_motion(s, e, *res);
    if (s.offer.motion.valid)
        estimate_velocity(s, report, res);
    ut::evidence::offer(s.offer, &s.memory);
    report_satellites(s, e, report, reuse, res);
    return first_failure;
}

}  // namespace

extern "C" {

ut_status ut_solver_config_init(ut_solver_config *config, size_t struct_size) {
    if (config == nullptr) return UT_ERR_NULL_ARGUMENT;
    if (struct_size < UT_SOLVER_CONFIG_SIZE_V1 || struct_size > UT_STRUCT_SIZE_MAX) return UT_ERR_STRUCT_VERSION;
    const ut_solver_config d = default_config();
    std::memset(static_cast<void *>(config), 0, struct_size);
    std::memcpy(static_cast<void *>(config), &d, std::min(struct_size, sizeof d));
    config->struct_size = static_cast<uint32_t>(std::min(struct_size, sizeof d));
    return UT_OK;
}

ut_status ut_epoch_init(ut_epoch *epoch, size_t struct_size) {
    if (epoch == nullptr) return UT_ERR_NULL_ARGUMENT;
    if (struct_size < UT_EPOCH_SIZE_V1 || struct_size > UT_STRUCT_SIZE_MAX) return UT_ERR_STRUCT_VERSION;
    std::memset(static_cast<void *>(epoch), 0, struct_size);
    epoch->struct_size = static_cast<uint32_t>(std::min(struct_size, sizeof *epoch));
    epoch->heading_deg = kNaN;
    for (ut_satellite_obs &o : epoch->sats) o.sigma_m = o.cn0_dbhz = kNaN;
    return UT_OK;
}

}  // extern "C"

namespace {

// The caller's config read into this version's layout and checked (NULL: the defaults).
ut_status read_config(const ut_solver_config *config, ut_solver_config *c) {
    *c = default_config();
    if (config != nullptr) {
        const ut_status v = ut::abi::read_versioned(*config, kConfigVersions, std::size(kConfigVersions), c);
        if (v != UT_OK) return v;
    }
    return config_valid(*c) ? UT_OK : UT_ERR_INVALID_CONFIG;
}

// Fills a solver placed in memory already (by either create function). Allocates nothing.
void init_solver(const ut_solver_config &c, const ut_map *map, bool caller_memory, ut_solver *s) {
    s->cfg = c;
    s->map = map;
    s->caller_memory = caller_memory;
    s->has_street = false;
    s->num_sats = 0;
    s->tan_half_ramp_los = std::tan(0.5 * c.ramp_width_los_deg * ut::kRadPerDeg);
    s->tan_half_ramp_reflection = std::tan(0.5 * c.ramp_width_reflection_deg * ut::kRadPerDeg);
    s->excluded = s->out[UT_MODE_STANDARD].fde_excluded;
    for (int i = 0; i < kMaxSatellites; ++i) s->excluded[i] = false;
    s->chi2_threshold[0] = kNaN;
    for (int dof = 1; dof <= kMaxSatellites; ++dof)
        s->chi2_threshold[dof] = ut::integrity::chi2_upper_quantile(c.false_alarm_prob, dof);
    s->cn0_settings = {c.cn0_los_zenith_dbhz, c.cn0_los_rolloff_db, c.cn0_ref_prior_weight,
                       c.cn0_ref_quantile, c.cn0_ref_time_constant_s};
    s->persistence = {c.persistence_weight, c.persistence_time_constant_s, c.persistence_max_gap_s,
                      c.persistence_max_turn_deg * ut::kRadPerDeg};
    s->carrier_settings = {c.carrier_smoothing != 0, c.carrier_smoothing_window_s, c.carrier_slip_threshold_m,
                           c.persistence_max_gap_s};
    ut::evidence::reset(s->cn0_settings, &s->memory);
    s->epoch_time_s = kNaN;
}

// Caller memory of any alignment: the solver starts at the first suitably aligned byte, so
// the size asked for covers the worst misalignment.
constexpr size_t kSolverMemoryBytes = sizeof(ut_solver) + alignof(ut_solver) - 1;

}  // namespace

extern "C" {

ut_status ut_solver_create(const ut_solver_config *config, const ut_map *map, ut_solver **solver) {
    if (solver == nullptr) return UT_ERR_NULL_ARGUMENT;
    *solver = nullptr;
    try {
        ut_solver_config c;
        const ut_status v = read_config(config, &c);
        if (v != UT_OK) return v;
        ut_solver *s = new (std::nothrow) ut_solver;
        if (s == nullptr) return UT_ERR_OUT_OF_MEMORY;
        init_solver(c, map, false, s);
        *solver = s;
        return UT_OK;
    } catch (...) {
        return UT_ERR_INTERNAL;
    }
}

ut_status ut_solver_memory_size(const ut_solver_config *config, size_t *bytes) {
    if (bytes == nullptr) return UT_ERR_NULL_ARGUMENT;
    *bytes = 0;
    ut_solver_config c;
    const ut_status v = read_config(config, &c);
    if (v != UT_OK) return v;
    *bytes = kSolverMemoryBytes;
    return UT_OK;
}

ut_status ut_solver_create_in(const ut_solver_config *config, const ut_map *map, void *memory, size_t bytes,
                              ut_solver **solver) {
    if (solver == nullptr) return UT_ERR_NULL_ARGUMENT;
    *solver = nullptr;
    if (memory == nullptr) return UT_ERR_NULL_ARGUMENT;
    try {
        ut_solver_config c;
        const ut_status v = read_config(config, &c);
        if (v != UT_OK) return v;
        if (bytes < kSolverMemoryBytes) return UT_ERR_MEMORY_TOO_SMALL;
        const uintptr_t address = reinterpret_cast<uintptr_t>(memory);
        const uintptr_t aligned = (address + alignof(ut_solver) - 1) & ~static_cast<uintptr_t>(alignof(ut_solver) - 1);
        // Default-initialised, as new ut_solver is: init_solver sets what the epoch reads first.
        ut_solver *s = ::new (reinterpret_cast<void *>(aligned)) ut_solver;
        init_solver(c, map, true, s);
        *solver = s;
        return UT_OK;
    } catch (...) {
        return UT_ERR_INTERNAL;
    }
}

void ut_solver_destroy(ut_solver *solver) {
    if (solver == nullptr) return;
    if (solver->caller_memory) {
        solver->~ut_solver();  // the memory stays the caller's
        return;
    }
    delete solver;
}

ut_status ut_solver_cn0_reference_get(const ut_solver *solver, ut_cn0_reference *out) {
    if (solver == nullptr || out == nullptr) return UT_ERR_NULL_ARGUMENT;
    ut::evidence::export_profile(solver->memory.cn0, out);
    return UT_OK;
}

ut_status ut_solver_cn0_reference_seed(ut_solver *solver, const ut_cn0_reference *profile) {
    if (solver == nullptr || profile == nullptr) return UT_ERR_NULL_ARGUMENT;
    if (!ut::evidence::profile_valid(*profile)) return UT_ERR_INVALID_CONFIG;
    ut::evidence::seed(solver->cn0_settings, *profile, &solver->memory.cn0);
    return UT_OK;
}

ut_status ut_solver_reset_evidence(ut_solver *solver) {
    if (solver == nullptr) return UT_ERR_NULL_ARGUMENT;
    ut::evidence::reset(solver->cn0_settings, &solver->memory);
    return UT_OK;
}

ut_status ut_solver_predict(const ut_solver *solver, int32_t gps_week, double tow_s, ut_prediction *out) {
    if (solver == nullptr || out == nullptr) return UT_ERR_NULL_ARGUMENT;
    if (!std::isfinite(tow_s)) return UT_ERR_NOT_FINITE;
    if (gps_week < 0 || tow_s < 0.0 || tow_s >= 604800.0) return UT_ERR_TIME_OUT_OF_RANGE;
    const ut::evidence::MotionState *ms = ut::evidence::latest_motion(solver->memory);
    if (ms == nullptr) return UT_ERR_NO_SOLUTION_YET;
    const double dt = gps_week * 604800.0 + tow_s - ms->time_s;
    if (!(dt >= 0.0)) return UT_ERR_TIME_OUT_OF_RANGE;
    const ut_solver_config &c = solver->cfg;
    const Vec3 x(ms->x[0], ms->x[1], ms->x[2]);
    const LocalFrame frame = local_frame(x);
    Eigen::Matrix3d p, v_cov = Eigen::Matrix3d::Zero();
    Vec3 v = Vec3::Zero();
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) p(a, b) = ms->cov[a][b];
    if (ms->has_velocity) {
        for (int a = 0; a < 3; ++a) {
            v(a) = ms->v[a];
            for (int b = 0; b < 3; ++b) v_cov(a, b) = ms->vcov[a][b];
        }
    } else {
        // Held in place; the speed it may have is horizontal.
        const Eigen::Matrix3d h = Eigen::Vector3d(1.0, 1.0, 0.0).asDiagonal();
        v_cov = frame.enu.transpose() * (sqr(c.prediction_speed_sigma_mps) * h) * frame.enu;
    }
    const double a2 = sqr(c.prediction_accel_sigma_mps2);
    const Vec3 xp = x + dt * v;
    // The velocity's uncertainty now: its own plus the acceleration over dt.
    const Eigen::Matrix3d v_now = v_cov + dt * dt * a2 * Eigen::Matrix3d::Identity();
    const Eigen::Matrix3d cov = p + dt * dt * v_cov + sqr(0.5 * dt * dt) * a2 * Eigen::Matrix3d::Identity();
    const Eigen::Matrix3d cov_enu = frame.enu * cov * frame.enu.transpose();
    const Eigen::Matrix3d v_now_enu = frame.enu * v_now * frame.enu.transpose();
    const ut::Geodetic g = nearby_geodetic(frame, xp);
    if (!std::isfinite(g.lat_rad) || !std::isfinite(g.lon_rad) || !cov_enu.allFinite())
        return UT_ERR_NOT_FINITE;
    ut_prediction r;
    std::memset(&r, 0, sizeof r);
    r.gps_week = gps_week;
    r.tow_s = tow_s;
    r.from_mode = ms->mode;
    r.age_s = dt;
    r.lat_deg = g.lat_rad * ut::kDegPerRad;
    r.lon_deg = g.lon_rad * ut::kDegPerRad;
    if (r.lon_deg > 180.0) r.lon_deg -= 360.0;
    if (r.lon_deg < -180.0) r.lon_deg += 360.0;
    r.height_m = g.height_m;
    r.sigma_h_m = std::sqrt(std::fmax(cov_enu(0, 0) + cov_enu(1, 1), 0.0));
    r.sigma_v_m = std::sqrt(std::fmax(cov_enu(2, 2), 0.0));
    r.has_velocity = ms->has_velocity ? 1 : 0;
    r.heading_deg = r.heading_sigma_deg = kNaN;
    for (double &vv : r.velocity_enu_mps) vv = kNaN;
    if (ms->has_velocity) {
        const Vec3 ve = frame.enu * v;
        for (int k = 0; k < 3; ++k) r.velocity_enu_mps[k] = ve(k);
        const double speed = std::hypot(ve.x(), ve.y());
        if (speed >= 1.0) {
            const Eigen::Vector2d along(ve.x() / speed, ve.y() / speed), across(-along.y(), along.x());
            const Eigen::Matrix2d vh = v_now_enu.topLeftCorner<2, 2>();
            const double s_along = std::sqrt(std::fmax(along.dot(vh * along), 0.0));
            const double s_across = std::sqrt(std::fmax(across.dot(vh * across), 0.0));
            if (speed > 3.0 * s_along) {
                r.heading_deg = ut::wrap_360_deg(std::atan2(ve.x(), ve.y()) * ut::kDegPerRad);
                r.heading_sigma_deg = std::atan2(s_across, speed) * ut::kDegPerRad;
            }
        }
    }
    *out = r;
    return UT_OK;
}

ut_status ut_solve(ut_solver *solver, const ut_epoch *epoch, ut_result *result) {
    if (solver == nullptr || epoch == nullptr || result == nullptr) return UT_ERR_NULL_ARGUMENT;
    try {
        return solve_epoch(*solver, *epoch, result);
    } catch (...) {
        return UT_ERR_INTERNAL;
    }
}

ut_status ut_result_to_measurement_corrections(const ut_result *result, ut_mode mode,
                                               ut_gnss_measurement_corrections *out) {
    if (result == nullptr || out == nullptr) return UT_ERR_NULL_ARGUMENT;
    const int m = enum_value(mode);
    if (m < 0 || m >= UT_NUM_MODES) return UT_ERR_INVALID_MODE;
    const ut_solution &sol = result->solutions[m];
    if (sol.status != UT_OK) return sol.status;
    out->latitude_degrees = sol.lat_deg;
    out->longitude_degrees = sol.lon_deg;
    out->altitude_meters = sol.height_m;
    const double ee = sol.cov_enu_m2[0][0], nn = sol.cov_enu_m2[1][1], en = sol.cov_enu_m2[0][1];
    const double major = 0.5 * (ee + nn) + std::sqrt(0.25 * sqr(ee - nn) + en * en);
    out->horizontal_position_uncertainty_meters = std::sqrt(std::fmax(major, 0.0));
    out->vertical_position_uncertainty_meters = std::sqrt(std::fmax(sol.cov_enu_m2[2][2], 0.0));
    out->toa_gps_nanoseconds_of_week = static_cast<uint64_t>(std::llround(result->tow_s * 1e9));
    out->has_environment_bearing = result->has_street;
    out->environment_bearing_degrees =
        result->has_street ? ut::wrap_360_deg(result->street.street_azimuth_deg) : kNaN;
    out->environment_bearing_uncertainty_degrees =
        result->has_street ? result->street_azimuth_sigma_deg : kNaN;
    out->num_satellites = 0;
    std::memset(out->reserved, 0, sizeof out->reserved);
    for (size_t i = 0; i < result->num_satellites && i < UT_MAX_SATELLITES; ++i) {
        const ut_sat_result &sr = result->sats[i];
        if (sr.use[UT_MODE_STANDARD] == UT_SAT_EXCLUDED_BELOW_MASK) continue;
        ut_gnss_single_sat_correction &c = out->sats[out->num_satellites++];
        std::memset(c.reserved, 0, sizeof c.reserved);
        c.constellation = sr.constellation;
        c.svid = sr.prn;
        c.single_sat_correction_flags = 0;
        c.prob_sat_is_los = c.excess_path_length_meters = c.excess_path_length_uncertainty_meters = kNaN;
        c.reflecting_plane.latitude_degrees = c.reflecting_plane.longitude_degrees = kNaN;
        c.reflecting_plane.altitude_meters = c.reflecting_plane.azimuth_degrees = kNaN;
        if (!result->has_street) continue;
        c.prob_sat_is_los = sr.prob_los;
        c.excess_path_length_meters = sr.expected_extra_path_m;
        c.excess_path_length_uncertainty_meters = sr.extra_path_sigma_m;
        c.single_sat_correction_flags = UT_GNSS_HAS_SAT_IS_LOS_PROBABILITY | UT_GNSS_HAS_EXCESS_PATH_LENGTH |
                                        UT_GNSS_HAS_EXCESS_PATH_LENGTH_UNC;
        if (sr.reflecting_facade.valid) {
            c.single_sat_correction_flags |= UT_GNSS_HAS_REFLECTING_PLANE;
            c.reflecting_plane.latitude_degrees = sr.reflecting_facade.lat_deg;
            c.reflecting_plane.longitude_degrees = sr.reflecting_facade.lon_deg;
            c.reflecting_plane.altitude_meters = sr.reflecting_facade.height_m;
            c.reflecting_plane.azimuth_degrees = sr.reflecting_facade.azimuth_deg;
        }
    }
    return UT_OK;
}

}  // extern "C"
