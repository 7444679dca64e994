// The epoch solver behind ut_solve(): the street's facade planes and each satellite's
// image geometry, the trench probabilities and their evidence, one epoch in the order of
// its modes, and the C API. Everything the epoch needs lives in the solver object,
// allocated once by ut_solver_create() (or placed in the caller's memory by
// ut_solver_create_in(), which allocates nothing at all); matrices are fixed-size Eigen
// types, so ut_solve() allocates nothing. The other parts of the solver:
// solve/solver_state.hpp.
#include "solve/solver_state.hpp"

namespace ut::solver {

// The struct sizes of each version, oldest first (ut.h "Binary compatibility").
constexpr size_t kConfigVersions[] = {UT_SOLVER_CONFIG_SIZE_V1, UT_SOLVER_CONFIG_SIZE_V2,
                                      UT_SOLVER_CONFIG_SIZE_V3};
constexpr size_t kEpochVersions[] = {UT_EPOCH_SIZE_V1, UT_EPOCH_SIZE_V2};
static_assert(kConfigVersions[std::size(kConfigVersions) - 1] == sizeof(ut_solver_config),
              "a new config field needs a new version size");
static_assert(kEpochVersions[std::size(kEpochVersions) - 1] == sizeof(ut_epoch),
              "a new epoch field needs a new version size");
static_assert(offsetof(ut_solver_config, velocity_estimation) == UT_SOLVER_CONFIG_SIZE_V1,
              "version 2 of the config starts where version 1 ended");
static_assert(offsetof(ut_solver_config, road_sigma_m) == UT_SOLVER_CONFIG_SIZE_V2,
              "version 3 of the config starts where version 2 ended");
static_assert(offsetof(ut_epoch, motion) == UT_EPOCH_SIZE_V1,
              "version 2 of the epoch starts where version 1 ended");

// The satellite position at transmission, in the ECEF frame of the reception time: the
// Earth turned by omega * flight time meanwhile. Small-angle series (theta ~ 5e-6 rad),
// exact to far below a micrometre.
Vec3 sagnac_rotated(const Vec3 &sat, const Vec3 &receiver) {
    const double theta = ut::kEarthRotation_rad_s * (sat - receiver).norm() / ut::kSpeedOfLight_m_s;
    const double s = theta - theta * theta * theta / 6.0;
    const double c = 1.0 - 0.5 * theta * theta;
    return {c * sat.x() + s * sat.y(), -s * sat.x() + c * sat.y(), sat.z()};
}

static Vec3 mirror(const Vec3 &p, const Vec3 &normal, double offset) {
    return p - 2.0 * (normal.dot(p) - offset) * normal;
}

static double spread_or_zero(double v) {
    return (finite(v) && v > 0.0) ? v : 0.0;
}

static Street make_street(const ut_match &m, double height_m) {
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
    s.num_openings = 0;
    s.along_track_m = m.along_track_m;
    return s;
}

// The matched arc's openings, if the map has any: the map's arc with the match's arc_id and
// arc_length_m (an override made from this map's candidates is one).
static void load_openings(const ut_map *map, const ut_match &m, Street *s) {
    ut_opening o[UT_MAX_OPENINGS_PER_ARC];
    s->num_openings = ut::map::match_openings(map, m, o);
    for (size_t k = 0; k < s->num_openings; ++k) s->openings[k] = {o[k].start_m, o[k].end_m, o[k].side};
}

// LOS geometry of satellite i seen from receiver r, and its image geometry in street
// (nullptr: the LOS part only, as the standard mode needs).
// offset: r's lateral offset from the street axis (lateral_offset), computed once per iterate.
void evaluate_geometry(const ut_solver &s, int i, const Vec3 &r, const Street *street, double offset,
                       SatGeometry *g) {
    const Vec3 sat = sagnac_rotated(s.sats[i].sat_ecef, r);
    const Vec3 d = sat - r;
    g->range_los = d.norm();
    g->u_los = d / g->range_los;
    if (street == nullptr) return;
    const Street &st = *street;
    const Vec3 u_enu = st.enu * g->u_los;
    g->sin_el = u_enu.z() > 0.0 ? u_enu.z() : 0.0;
    g->cos_el = std::sqrt(u_enu.x() * u_enu.x() + u_enu.y() * u_enu.y());  // a unit vector: no hypot
    const double sin_a = st.sin_azimuth, cos_a = st.cos_azimuth;
    // sin(az - alpha) from the horizontal components, without an atan2.
    g->sin_beta = g->cos_el > 0.0 ? (u_enu.x() * cos_a - u_enu.y() * sin_a) / g->cos_el : 0.0;
    g->cos_beta = g->cos_el > 0.0 ? (u_enu.x() * sin_a + u_enu.y() * cos_a) / g->cos_el : 1.0;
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

// The direct ray in view through an opening of the matched arc (ut_classify_with_openings).
static bool through_opening(const ut_solver &s, const SatGeometry &g, double offset_m) {
    const Street &st = s.street;
    return st.num_openings > 0 &&
           ut::trench::direct_through_opening(
               st.trench, s.cfg.antenna_height_m, clamp_inside(st, offset_m), st.along_track_m, st.openings,
               st.num_openings, UT_OPENING_MARGIN_M, g.sin_beta, g.cos_beta, g.sin_el, g.cos_el);
}

static void make_los(ut::trench::Geometry *det) {
    det->path = UT_PATH_LOS;
    det->extra_path_m = 0.0;
    det->reflecting_side = 0;
}

// The state alone (the boundary elevations are NaN): what the iterations need.
ut::trench::Geometry classify_at(const ut_solver &s, const SatGeometry &g, double offset_m) {
    ut::trench::Geometry det =
        ut::trench::classify_state(s.street.trench, s.cfg.antenna_height_m, clamp_inside(s.street, offset_m),
                                   g.sin_beta, g.sin_el, g.cos_el);
    if (det.path != UT_PATH_LOS && through_opening(s, g, offset_m)) make_los(&det);
    return det;
}

// With el01 and el12, for the report.
ut::trench::Geometry classify_full(const ut_solver &s, const SatGeometry &g, double offset_m) {
    ut::trench::Geometry det =
        ut::trench::classify(s.street.trench, s.cfg.antenna_height_m, clamp_inside(s.street, offset_m),
                             g.sin_beta, g.sin_el, g.cos_el);
    if (det.path != UT_PATH_LOS && through_opening(s, g, offset_m)) make_los(&det);
    return det;
}

// A boundary elevation atan2(rise, run) (rise >= 0, run > 0) against the satellite's: the
// cross and dot products of (cos el, sin el) and (run, rise), whose atan2 is el - boundary.
struct Boundary {
    double cross, dot;
};

static Boundary boundary(const SatGeometry &g, double rise, double run) {
    return {g.sin_el * run - g.cos_el * rise, g.cos_el * run + g.sin_el * rise};
}

// clamp((el - boundary)/width + 1/2, 0, 1); the atan2 only inside the ramp.
static double ramp(const Boundary &b, double width_rad, double tan_half_width) {
    if (b.cross >= tan_half_width * b.dot) return 1.0;
    if (-b.cross >= tan_half_width * b.dot) return 0.0;
    const double v = std::atan2(b.cross, b.dot) / width_rad + 0.5;
    return v < 0.0 ? 0.0 : (v > 1.0 ? 1.0 : v);
}

static double normal_cdf(const Boundary &b, double sigma) {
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
static void apply_prior_and_cn0(const ut_solver_config &c, const SatInput &si, double prob[kNumStates],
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
    // In view through an opening (t->det is then LOS): P0 = 1, as for a facade below the antenna.
    const bool opened = st.num_openings > 0 && t->det.path == UT_PATH_LOS && through_opening(s, g, offset_m);
    if (h_s > 0.0 && a > 0.0 && !opened) {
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

// The road constraint (ut.h "Road constraint"): a vehicle's antenna lies on the matched
// arc's carriageway, so each trench mode's position is moved as by a measurement of its
// lateral offset from the arc's axis, zero with sigma road_sigma_m: x += K (0 - o), K = P h / S,
// S = h^T P h + sigma^2, h the left normal. Only where the offset agrees with that
// measurement (o^2 / S <= road_gate_chi2): a solution far across the axis says the match is
// the wrong arc (a parallel carriageway, a cross street at a junction), and is left alone.
// The covariances are left as they are: the levels take no credit for a constraint only as
// right as the match, which they cannot see.
static void hold_on_road(ut_solver &s) {
    const ut_solver_config &c = s.cfg;
    if (!(c.road_sigma_m > 0.0) || !s.has_street) return;
    const double road_var = sqr(c.road_sigma_m);
    Vec h = Vec::Zero();
    h.head<3>() = s.street.left_normal;
    for (int m : {UT_MODE_LOS_ONLY, UT_MODE_CORRECTED, UT_MODE_PROBABILISTIC}) {
        ModeOutput &mo = s.out[m];
        if (!(c.modes & UT_MODE_BIT(m)) || mo.status != UT_OK) continue;
        const double offset = lateral_offset(s.street, mo.x.head<3>());
        const Vec ph = mo.total_cov * h;
        const double innovation_var = h.dot(ph) + road_var;
        if (!(innovation_var > 0.0) || sqr(offset) > c.road_gate_chi2 * innovation_var) continue;
        mo.x -= ph * (offset / innovation_var);
    }
}

static ut_status solve_epoch(ut_solver &s, const ut_epoch &caller_epoch, ut_result *res) {
    const ut_solver_config &c = s.cfg;
    std::memset(static_cast<void *>(res), 0, sizeof *res);  // reserved fields and unused slots are zero
    res->gps_week = caller_epoch.gps_week;                  // in every epoch version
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
        const ut_status v =
            ut::abi::read_versioned(caller_epoch, kEpochVersions, std::size(kEpochVersions), &s.epoch_copy);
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
            load_openings(s.map, res->street, &s.street);
            res->has_street = 1;
        }
    }
    prepare_evidence(s, e);

    // Standard first: it is the starting point of the others.
    ModeOutput &std_out = s.out[UT_MODE_STANDARD];
    // Not asked for, it is only the others' starting point, which their own iterations refine:
    // a step below kStartStepM leaves it within |step|^2 / range (< 1 mm) of the converged one.
    constexpr double kStartStepM = 100.0;
    const bool std_wanted = (c.modes & UT_MODE_BIT(UT_MODE_STANDARD)) != 0;
    std_out.status = solve_mode(s, Kind::Standard, start_vector(e),
                                std_wanted ? c.convergence_m : kStartStepM, &std_out, std_wanted);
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
    // Corrected from the standard solution; LOS-only from the corrected one: from a fix the
    // NLOS biased, LOS-only has no model to pull it back and keeps the satellites that look LOS
    // from there. Probabilistic from the corrected one when it stays in the street (its few EM
    // iterations start closer), else from the standard one. Corrected is solved as a start when
    // only the others are asked for, so that no mode's solution depends on which other modes
    // were requested. Probabilistic last, as the per-satellite report reuses its state.
    const int trench_order[3] = {UT_MODE_CORRECTED, UT_MODE_LOS_ONLY, UT_MODE_PROBABILISTIC};
    bool corrected_ok = false, corrected_in_street = false;
    for (int m : trench_order) {
        ModeOutput &mo = s.out[m];
        mo.iterations = 0;
        mo.used = 0;
        const bool wanted = (c.modes & UT_MODE_BIT(m)) != 0;
        const bool as_start = m == UT_MODE_CORRECTED &&
                              (c.modes & (UT_MODE_BIT(UT_MODE_LOS_ONLY) | UT_MODE_BIT(UT_MODE_PROBABILISTIC))) != 0;
        if (!wanted && !as_start) continue;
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

    hold_on_road(s);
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
    if (s.offer.motion.valid) estimate_velocity(s, report, res);
    ut::evidence::offer(s.offer, &s.memory);
    report_satellites(s, e, report, reuse, res);
    return first_failure;
}

}  // namespace ut::solver

using namespace ut::solver;  // the parts, for the C API below

extern "C" {

ut_status ut_solver_config_init(ut_solver_config *config, size_t struct_size) {
    if (config == nullptr) return UT_ERR_NULL_ARGUMENT;
    if (struct_size < UT_SOLVER_CONFIG_SIZE_V1 || struct_size > UT_STRUCT_SIZE_MAX)
        return UT_ERR_STRUCT_VERSION;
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
        const uintptr_t aligned =
            (address + alignof(ut_solver) - 1) & ~static_cast<uintptr_t>(alignof(ut_solver) - 1);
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
