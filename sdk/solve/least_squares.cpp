// The least-squares core of every mode: the design rows, Gauss-Newton with the trench
// states following the estimate and then frozen, the hold on a facade, and the post-fit
// residuals and likelihood of the converged solution.
#include "solve/solver_state.hpp"

namespace ut::solver {

Vec make_row(const Vec3 &u, int clock_col) {
    Vec h = Vec::Zero();
    h.head<3>() = -u;
    h(clock_col) = 1.0;
    return h;
}

static int present_clocks(const ut_solver &s, int num_rows) {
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
static bool hold_inside_facades(const Street &st, const Vec3 &r, const ut::solve::SharedMixtureInput &in,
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

// The evidence of one satellite at iterate x: the geometric prior with its C/N0 (steps 1-3 of
// docs/trench-model.md section 4), then its residual before correction (step 4, when
// residual_evidence is on), into t. means: the states' corrections at this iterate.
static void update_evidence(const ut_solver &s, const SatGeometry &g, double offset, const SatInput &si,
                            double residual_m, const double means[kNumStates], bool first, SatTrench *t) {
    trench_probabilities(s, g, offset, si, t);
    if (s.cfg.residual_evidence) apply_residual_evidence(s.cfg, si.noise_var, residual_m, means, first, t);
}

// One iterate's rows, for gauss_newton below. follow: the states follow the estimate at this
// iterate (else they stay as the last following iterate left them).
struct Iterate {
    Kind kind;
    const Street *street;  // the street's images for the trench modes, nullptr for standard
    Vec3 r;                // the position of the iterate
    double offset;         // its lateral offset from the street axis (0 without a street)
    int it;                // the iteration's number, from 0
    bool follow;
};

// A LOS-only or corrected satellite: its state (decided by the evidence or by the geometry
// alone, state_decision) and, unless that leaves it out, its row's direction and predicted
// range. Returns false for a satellite the mode leaves out (BLOCKED; reflected in LOS-only).
// changed: set when the state differs from the last iterate's.
static bool deterministic_row(ut_solver &s, const Iterate &k, int i, const SatGeometry &g, Vec3 *u,
                              double *predicted, bool *changed) {
    const ut_solver_config &c = s.cfg;
    const ut_path before = k.it == 0 ? UT_PATH_LOS : s.det_state[i].path;  // read only when it > 0
    if (k.follow && c.state_decision == UT_DECISION_EVIDENCE) {
        // The probabilistic mode's evidence, then its single most probable state.
        SatTrench &t = s.trench[i];
        double means[kNumStates];
        state_means(s, g, means);
        update_evidence(s, g, k.offset, s.sats[i], s.sats[i].range_m - *predicted, means, k.it == 0, &t);
        s.det_state[i] = t.det;
        s.det_state[i].path = most_probable_path(t);
    } else if (k.follow) {
        s.det_state[i] = classify_at(s, g, k.offset);
    }
    const ut_path path = s.det_state[i].path;
    if (k.follow && (k.it == 0 || path != before)) *changed = true;
    if (path == UT_PATH_BLOCKED || (k.kind == Kind::LosOnly && path != UT_PATH_LOS)) return false;
    if (path == UT_PATH_ONE_REFLECTION) *u = g.u_one, *predicted += g.extra_one;
    if (path == UT_PATH_TWO_REFLECTIONS) *u = g.u_two, *predicted += g.extra_two;
    return true;
}

// A probabilistic satellite, row n: its states' probabilities, corrections and variances into
// s.prob / s.mean / s.var, its row's direction the probability-weighted mean of the states'
// (the shared linearisation of the closed form), and its weight (frozen with the
// probabilities: weights that moved with the estimate would turn Gauss-Newton into a slowly
// contracting reweighting).
static void probabilistic_row(ut_solver &s, const Iterate &k, int i, int n, const SatGeometry &g,
                              double predicted, Vec3 *u, double *w) {
    const ut_solver_config &c = s.cfg;
    const SatInput &si = s.sats[i];
    SatTrench &t = s.trench[i];
    state_means(s, g, s.mean[n]);
    if (k.follow) update_evidence(s, g, k.offset, si, si.range_m - predicted, s.mean[n], k.it == 0, &t);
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
    *u = mean_u;
    if (k.follow) t.weight = c.prob_deweight ? 1.0 / (si.noise_var + std::fmax(e2 - e * e, 0.0)) : *w;
    *w = t.weight;
}

// Every used satellite's row at iterate k into s.rows / s.weight / s.noise_var / s.prefit
// (s.row_sat: the satellite of each row), and for the single-state modes one certain state with
// no correction (the closed form then reduces to plain WLS). Returns the number of rows.
static int build_rows(ut_solver &s, const Iterate &k, const Vec &x, bool *changed) {
    const bool deterministic = k.kind == Kind::LosOnly || k.kind == Kind::Corrected;
    int n = 0;
    for (int i = 0; i < s.num_sats; ++i) {
        const SatInput &si = s.sats[i];
        if (!si.usable || s.excluded[i]) continue;
        SatGeometry &g = s.geo[i];
        evaluate_geometry(s, i, k.r, k.street, k.offset, &g);
        Vec3 u = g.u_los;
        double predicted = g.range_los + x(si.clock_col);
        double w = 1.0 / si.noise_var;
        if (deterministic && !deterministic_row(s, k, i, g, &u, &predicted, changed)) continue;
        if (k.kind == Kind::Probabilistic) probabilistic_row(s, k, i, n, g, predicted, &u, &w);
        s.row_sat[n] = i;
        s.rows[n] = make_row(u, si.clock_col);
        s.weight[n] = w;
        s.noise_var[n] = si.noise_var;
        s.prefit[n] = si.range_m - predicted;
        ++n;
    }
    if (k.kind != Kind::Probabilistic)
        for (int q = 0; q < n; ++q)
            for (int st = 0; st < kNumStates; ++st)
                s.prob[q][st] = st == 0 ? 1.0 : 0.0, s.mean[q][st] = 0.0, s.var[q][st] = 0.0;
    return n;
}

// The converged solution x of n rows, whose last step was dx: the post-fit residuals under the
// mode's own model (a mixture over the states, with the priors rather than the residual-
// updated probabilities, or a single Gaussian), their log-likelihood, and the variance factor
// (residuals larger than the weights say are evidence the model is too optimistic for this
// epoch: the unit-variance estimate scales the UTPL covariance, never down).
static void converged_output(ut_solver &s, Kind kind, int n, const Vec &x,
                             const ut::solve::MixtureResult &mix, ModeOutput *out) {
    out->x = x;
    out->wls_cov = mix.wls_cov;
    out->total_cov = mix.cov;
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
            density +=
                prior[st] * std::exp(-0.5 * sqr(res - s.mean[k][st]) / v) / std::sqrt(2.0 * ut::kPi * v);
        }
        ll += std::log(std::fmax(density, 1e-300));
    }
    out->log_likelihood = ll;
    const int dof = n - 3 - present_clocks(s, n);
    out->variance_factor = 1.0;
    if (s.cfg.utpl_variance_factor && dof > 0) out->variance_factor = std::fmax(1.0, chi2 / dof);
    out->total_cov *= out->variance_factor;
}

// Iterated WLS for one mode from x. Rows are rebuilt at every iterate; the trench states
// follow the estimate for the first reclassify_iterations iterations (the deterministic ones
// until they stop changing, at most twice as long: a state flipping back and forth across a
// boundary is then frozen where it stands), then are frozen.
// convergence_m: the step below which the iteration stops (the configuration's, or a looser
// one for a standard solve that is only a starting point).
ut_status gauss_newton(ut_solver &s, Kind kind, Vec x, double convergence_m, ModeOutput *out) {
    const ut_solver_config &c = s.cfg;
    out->iterations = 0;
    out->used = 0;
    const bool deterministic = kind == Kind::LosOnly || kind == Kind::Corrected;
    const int follow_limit = deterministic ? 2 * c.reclassify_iterations : c.reclassify_iterations;
    // The last iteration that moves the probabilistic states: from there the model is fixed
    // and smooth, so a Gauss-Newton step below kSettledStepM is already the answer; the step
    // after it would only take up the ranges' curvature, |dx|^2 / (2 * 1.9e7 m) < 3
    // micrometres. Unless the step crosses a facade, where the image model changes.
    constexpr double kSettledStepM = 10.0;
    const int last_follow_it = std::max(c.reclassify_iterations, 1) - 1;
    Iterate k;
    k.kind = kind;
    k.street = kind != Kind::Standard && s.has_street ? &s.street : nullptr;
    bool states_changed = true;
    for (int it = 0; it < c.max_iterations; ++it) {
        k.r = x.head<3>();
        k.it = it;
        k.follow = it == 0 || (it < follow_limit && states_changed);
        k.offset = k.street != nullptr ? lateral_offset(*k.street, k.r) : 0.0;
        bool changed_now = false;
        const int n = build_rows(s, k, x, &changed_now);
        out->used = n;
        if (k.follow && deterministic) states_changed = changed_now;
        if (n < 3 + present_clocks(s, n)) return UT_ERR_TOO_FEW_SATELLITES;
        ut::solve::SharedMixtureInput in;
        in.num_sats = n;
        in.rows = s.rows;
        in.weight = s.weight;
        in.noise_var = s.noise_var;
        in.prefit = s.prefit;
        in.prob = s.prob;
        in.mean = s.mean;
        in.var = s.var;
        ut::solve::MixtureResult mix;
        const bool last_follow = kind == Kind::Probabilistic && it == last_follow_it;
        // The covariance only where the iteration stops, at the same linearisation.
        if (!ut::solve::mixture_closed_form(in, false, &mix, last_follow ? kSettledStepM : convergence_m))
            return UT_ERR_SINGULAR_GEOMETRY;
        out->iterations = it + 1;
        if (!mix.dx.allFinite()) return UT_ERR_NOT_CONVERGED;
        if (kind == Kind::Probabilistic && !k.follow && k.street != nullptr &&
            !hold_inside_facades(*k.street, k.r, in, &mix))
            return UT_ERR_SINGULAR_GEOMETRY;
        bool converged = mix.has_cov && mix.dx.head<3>().norm() < convergence_m;
        if (mix.has_cov && last_follow) {
            converged = true;
            if (k.street != nullptr) {
                const double o0 = lateral_offset(*k.street, k.r),
                             o1 = lateral_offset(*k.street, k.r + mix.dx.head<3>());
                converged = (o0 == clamp_inside(*k.street, o0)) == (o1 == clamp_inside(*k.street, o1));
            }
        }
        if (!converged && mix.has_cov) mix.has_cov = false;  // another iteration follows
        x += mix.dx;
        if (converged) {
            converged_output(s, kind, n, x, mix, out);
            return UT_OK;
        }
    }
    return UT_ERR_NOT_CONVERGED;
}

}  // namespace ut::solver
