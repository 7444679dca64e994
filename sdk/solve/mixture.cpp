#include "solve/mixture.hpp"

#include <cmath>
#include <memory>

#include <Eigen/Cholesky>

namespace ut::solve {

namespace {

// Unknowns no row touches get a unit diagonal; a zero diagonal elsewhere means the
// geometry cannot determine them.
void pad_unused(Mat &normal) {
    for (int k = 0; k < kMaxUnknowns; ++k)
        if (normal(k, k) == 0.0) normal(k, k) = 1.0;
}

// m += w h h^T over the non-zero entries of h only: a pseudorange row has four (the
// position and its constellation's clock) of kMaxUnknowns.
void add_outer(Mat &m, const Vec &h, double w) {
    int idx[kMaxUnknowns];
    int k = 0;
    for (int j = 0; j < kMaxUnknowns; ++j)
        if (h(j) != 0.0) idx[k++] = j;
    for (int a = 0; a < k; ++a) {
        const double wa = w * h(idx[a]);
        for (int b = 0; b < k; ++b) m(idx[a], idx[b]) += wa * h(idx[b]);
    }
}

bool factor_ok(const Eigen::LDLT<Mat> &ldlt) {
    if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) return false;
    const auto d = ldlt.vectorD();
    const double max_d = d.cwiseAbs().maxCoeff();
    return d.minCoeff() > 1e-12 * max_d;
}

struct Enumerator {
    const EnumerationInput &in;
    EnumerationWorkspace &ws;
    int branching[kMaxSatellites];
    int num_branching = 0;
    // best_rest[d]: the largest probability a hypothesis can gain from depth d down.
    double best_rest[kMaxSatellites + 1];
    uint64_t budget = 0;
    uint64_t evaluated = 0;
    uint64_t row_updates = 0;
    uint64_t solved = 0;
    double mass_dropped = 0.0;
    double mass_kept = 0.0;
    Vec first_moment = Vec::Zero();
    Mat second_moment = Mat::Zero();

    static void add(const StateRow &s, double noise_var, Mat &normal, Vec &rhs, Mat &meat) {
        const double w = s.weight;
        add_outer(normal, s.row, w);
        rhs.noalias() += (w * s.prefit) * s.row;
        add_outer(meat, s.row, w * w * (noise_var + s.var));
    }

    void leaf(const Mat &normal_in, const Vec &rhs, const Mat &meat, double weight) {
        ++evaluated;
        Mat normal = normal_in;
        pad_unused(normal);
        const Eigen::LDLT<Mat> ldlt(normal);
        if (!factor_ok(ldlt)) {
            mass_dropped += weight;
            return;
        }
        const Vec dx = ldlt.solve(rhs);
        const Mat inv = ldlt.solve(Mat::Identity());
        const Mat cov = inv * meat * inv;
        ++solved;
        mass_kept += weight;
        first_moment.noalias() += weight * dx;
        second_moment.noalias() += weight * (cov + dx * dx.transpose());
    }

    // Walks the hypotheses below depth; the partial sums of depth are ws.*[depth].
    void descend(int depth, double weight) {
        if (depth == num_branching) {
            leaf(ws.normal[depth], ws.rhs[depth], ws.meat[depth], weight);
            return;
        }
        const int sat = branching[depth];
        for (int s = 0; s < kNumStates; ++s) {
            const StateRow &state = in.states[sat][s];
            if (state.prob <= 0.0) continue;
            const double w = weight * state.prob;
            // The margin keeps a subtree whose best hypothesis sits at the threshold up to
            // round-off: the leaf test then decides, as if the subtree had been walked.
            const bool cannot_retain = w * best_rest[depth + 1] * (1.0 + 1e-12) < in.prune_weight;
            if (w < in.prune_weight || cannot_retain || evaluated >= budget) {
                mass_dropped += w;
                continue;
            }
            ++row_updates;
            ws.normal[depth + 1] = ws.normal[depth];
            ws.meat[depth + 1] = ws.meat[depth];
            ws.rhs[depth + 1] = ws.rhs[depth];
            add(state, in.noise_var[sat], ws.normal[depth + 1], ws.rhs[depth + 1], ws.meat[depth + 1]);
            descend(depth + 1, w);
        }
    }
};

}  // namespace

bool mixture_closed_form(const SharedMixtureInput &in, bool want_cov, MixtureResult *out,
                         double cov_if_step_below_m) {
    Mat normal = Mat::Zero();
    Vec rhs = Vec::Zero();
    const auto moments = [&in](int i, double *mean, double *second) {
        *mean = *second = 0.0;
        for (int s = 0; s < kNumStates; ++s) {
            const double p = in.prob[i][s];
            if (p <= 0.0) continue;
            *mean += p * in.mean[i][s];
            *second += p * (in.var[i][s] + in.mean[i][s] * in.mean[i][s]);
        }
    };
    for (int i = 0; i < in.num_sats; ++i) {
        double mean, second;
        moments(i, &mean, &second);
        const double w = in.weight[i];
        const Vec &h = in.rows[i];
        add_outer(normal, h, w);
        rhs.noalias() += (w * (in.prefit[i] - mean)) * h;
    }
    pad_unused(normal);
    const Eigen::LDLT<Mat> ldlt(normal);
    if (!factor_ok(ldlt)) return false;
    out->dx = ldlt.solve(rhs);
    out->has_cov = want_cov || out->dx.head<3>().norm() < cov_if_step_below_m;
    if (out->has_cov) {
        Mat meat = Mat::Zero();
        for (int i = 0; i < in.num_sats; ++i) {
            double mean, second;
            moments(i, &mean, &second);
            const double w = in.weight[i];
            add_outer(meat, in.rows[i], w * w * (in.noise_var[i] + std::fmax(second - mean * mean, 0.0)));
        }
        // K diag(noise + Var Delta) K^T with K = N^-1 H^T W, i.e. the sandwich N^-1 M N^-1.
        const Mat inv = ldlt.solve(Mat::Identity());
        out->wls_cov = inv;
        out->cov = inv * meat * inv;
    }
    out->hypotheses = out->evaluated = out->row_updates = 0;
    out->mass_dropped = 0.0;
    return true;
}

bool mixture_enumerate(const EnumerationInput &in, MixtureResult *out) {
    std::unique_ptr<EnumerationWorkspace> own;
    EnumerationWorkspace *ws = in.workspace;
    if (ws == nullptr) ws = (own = std::make_unique<EnumerationWorkspace>()).get();
    Enumerator e{in, *ws, {}, 0, {}, 0, 0, 0, 0, 0.0, 0.0, Vec::Zero(), Mat::Zero()};
    e.budget = in.max_hypotheses < kMaxHypothesesCeiling ? in.max_hypotheses : kMaxHypothesesCeiling;
    // Satellites with a single possible state contribute the same rows to every hypothesis:
    // add them once instead of at every node.
    Mat &normal = ws->normal[0], &meat = ws->meat[0];
    Vec &rhs = ws->rhs[0];
    normal.setZero();
    meat.setZero();
    rhs.setZero();
    double base_weight = 1.0;
    for (int i = 0; i < in.num_sats; ++i) {
        int nonzero = 0, only = 0;
        for (int s = 0; s < kNumStates; ++s)
            if (in.states[i][s].prob > 0.0) ++nonzero, only = s;
        if (nonzero == 0) return false;
        if (nonzero == 1) {
            Enumerator::add(in.states[i][only], in.noise_var[i], normal, rhs, meat);
            base_weight *= in.states[i][only].prob;
        } else {
            e.branching[e.num_branching++] = i;
        }
    }
    e.best_rest[e.num_branching] = 1.0;
    for (int d = e.num_branching - 1; d >= 0; --d) {
        double best = 0.0;
        for (int st = 0; st < kNumStates; ++st) best = std::fmax(best, in.states[e.branching[d]][st].prob);
        e.best_rest[d] = best * e.best_rest[d + 1];
    }
    e.descend(0, base_weight);
    out->evaluated = e.evaluated;
    out->row_updates = e.row_updates;
    if (e.solved == 0 || !(e.mass_kept > 0.0)) return false;
    const Vec mean = e.first_moment / e.mass_kept;
    out->dx = mean;
    out->cov = e.second_moment / e.mass_kept - mean * mean.transpose();
    out->wls_cov.setZero();
    out->hypotheses = e.solved;
    const double total = e.mass_kept + e.mass_dropped;
    out->mass_dropped = total > 0.0 ? e.mass_dropped / total : 1.0;
    return true;
}

}  // namespace ut::solve
