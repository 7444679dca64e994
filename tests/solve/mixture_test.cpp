// The O(n) closed form against a brute-force enumeration of all 3^n hypotheses written
// here from scratch (each hypothesis' WLS solved with dynamic Eigen matrices), and against
// the SDK's own enumeration, on random geometries and random probabilities, n <= 10.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Dense>

#include "integrity/protection.hpp"
#include "solve/mixture.hpp"

namespace {

namespace us = ut::solve;

constexpr double kTolPositionM = 1e-6;
constexpr double kTolCovM2 = 1e-6;
constexpr int kStates = 3;  // LOS, one, two: the 3^n of the model

struct Problem {
    int n = 0, m = 0;
    Eigen::MatrixXd h;  // n x m
    std::vector<double> w, noise_var, y;
    std::vector<std::array<double, us::kNumStates>> p, mu, v;
};

Problem random_problem(int n, std::mt19937_64 &rng, bool two_clocks) {
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    Problem pr;
    pr.n = n;
    pr.m = two_clocks ? 5 : 4;
    pr.h = Eigen::MatrixXd::Zero(n, pr.m);
    for (int i = 0; i < n; ++i) {
        const double az = 2 * M_PI * uni(rng), el = (10.0 + 80.0 * uni(rng)) * M_PI / 180;
        pr.h(i, 0) = -std::cos(el) * std::sin(az);
        pr.h(i, 1) = -std::cos(el) * std::cos(az);
        pr.h(i, 2) = -std::sin(el);
        pr.h(i, (two_clocks && i % 2 == 1) ? 4 : 3) = 1.0;
        const double sigma = 0.5 + 5.0 * uni(rng);
        pr.noise_var.push_back(sigma * sigma);
        pr.w.push_back(1.0 / (sigma * sigma * (0.5 + uni(rng))));  // weights need not be 1/noise
        pr.y.push_back(30.0 * (uni(rng) - 0.5));
        std::array<double, us::kNumStates> p{}, mu{}, v{};
        double sum = 0;
        for (int s = 0; s < kStates; ++s) {
            p[s] = uni(rng) < 0.25 ? 0.0 : uni(rng);  // some states impossible
            sum += p[s];
        }
        if (sum == 0) p[0] = sum = 1;
        for (int s = 0; s < kStates; ++s) p[s] /= sum;
        mu[1] = 20 * uni(rng);
        mu[2] = mu[1] + 20 * uni(rng);
        v[1] = 4 * uni(rng);
        v[2] = 4 * uni(rng);
        pr.p.push_back(p);
        pr.mu.push_back(mu);
        pr.v.push_back(v);
    }
    return pr;
}

struct Brute {
    Eigen::VectorXd mean;
    Eigen::MatrixXd cov;
    long hypotheses = 0;
};

// All 3^n assignments, each solved from scratch:
// x_h = (H^T W H)^-1 H^T W (y - mu_h), P_h = A diag(noise + v_h) A^T with A = (H^T W H)^-1 H^T W.
Brute brute_force(const Problem &pr) {
    const int n = pr.n, m = pr.m;
    long total = 1;
    for (int i = 0; i < n; ++i) total *= kStates;
    Eigen::VectorXd sum_x = Eigen::VectorXd::Zero(m);
    Eigen::MatrixXd sum_xx = Eigen::MatrixXd::Zero(m, m);
    double sum_w = 0;
    Brute b;
    Eigen::VectorXd wv(n);
    for (int i = 0; i < n; ++i) wv(i) = pr.w[i];
    const Eigen::MatrixXd a =
        (pr.h.transpose() * wv.asDiagonal() * pr.h).inverse() * pr.h.transpose() * wv.asDiagonal();
    for (long code = 0; code < total; ++code) {
        long c = code;
        double weight = 1;
        Eigen::VectorXd corrected(n), var(n);
        for (int i = 0; i < n; ++i) {
            const int s = static_cast<int>(c % kStates);
            c /= kStates;
            weight *= pr.p[i][s];
            corrected(i) = pr.y[i] - pr.mu[i][s];
            var(i) = pr.noise_var[i] + pr.v[i][s];
        }
        if (weight == 0) continue;
        ++b.hypotheses;
        const Eigen::VectorXd x = a * corrected;
        const Eigen::MatrixXd p = a * var.asDiagonal() * a.transpose();
        sum_w += weight;
        sum_x += weight * x;
        sum_xx += weight * (p + x * x.transpose());
    }
    b.mean = sum_x / sum_w;
    b.cov = sum_xx / sum_w - b.mean * b.mean.transpose();
    return b;
}

void sdk_inputs(const Problem &pr, std::vector<us::Vec> *rows) {
    rows->assign(pr.n, us::Vec::Zero());
    for (int i = 0; i < pr.n; ++i)
        for (int k = 0; k < pr.m; ++k) (*rows)[i](k) = pr.h(i, k);
}

TEST(Mixture, ClosedFormAndSdkEnumerationEqualBruteForce) {
    std::mt19937_64 rng(20261214);
    for (int n = 6; n <= 10; ++n) {
        const int trials = n <= 8 ? 3 : 1;
        for (int trial = 0; trial < trials; ++trial) {
            const Problem pr = random_problem(n, rng, trial % 2 == 1 && n >= 5);
            const Brute b = brute_force(pr);

            std::vector<us::Vec> rows;
            sdk_inputs(pr, &rows);
            double prob[us::kMaxSatellites][us::kNumStates], mean[us::kMaxSatellites][us::kNumStates],
                var[us::kMaxSatellites][us::kNumStates];
            for (int i = 0; i < n; ++i)
                for (int s = 0; s < us::kNumStates; ++s)
                    prob[i][s] = pr.p[i][s], mean[i][s] = pr.mu[i][s], var[i][s] = pr.v[i][s];
            us::SharedMixtureInput in;
            in.num_sats = n;
            in.rows = rows.data();
            in.weight = pr.w.data();
            in.noise_var = pr.noise_var.data();
            in.prefit = pr.y.data();
            in.prob = prob;
            in.mean = mean;
            in.var = var;
            us::MixtureResult closed;
            ASSERT_TRUE(us::mixture_closed_form(in, true, &closed));

            static us::StateRow states[us::kMaxSatellites][us::kNumStates];
            for (int i = 0; i < n; ++i)
                for (int s = 0; s < us::kNumStates; ++s)
                    states[i][s] = {rows[i], pr.w[i], pr.y[i] - pr.mu[i][s], pr.v[i][s], pr.p[i][s]};
            us::EnumerationInput ein;
            ein.num_sats = n;
            ein.states = states;
            ein.noise_var = pr.noise_var.data();
            ein.prune_weight = 0.0;
            ein.max_hypotheses = 100000000;
            us::MixtureResult enumerated;
            ASSERT_TRUE(us::mixture_enumerate(ein, &enumerated));
            EXPECT_EQ(static_cast<long>(enumerated.hypotheses), b.hypotheses);
            EXPECT_EQ(enumerated.mass_dropped, 0.0);

            for (int k = 0; k < pr.m; ++k) {
                EXPECT_NEAR(closed.dx(k), b.mean(k), kTolPositionM) << "n " << n << " unknown " << k;
                EXPECT_NEAR(enumerated.dx(k), b.mean(k), kTolPositionM) << "n " << n << " unknown " << k;
                for (int l = 0; l < pr.m; ++l) {
                    // Random geometries with n = m reach 1e4-1e5 m^2, where double round-off of
                    // the two summation orders alone is 1e-5 m^2: the tolerance scales.
                    const double tol = kTolCovM2 * std::fmax(1.0, std::fabs(b.cov(k, l)) * 1e-3);
                    EXPECT_NEAR(closed.cov(k, l), b.cov(k, l), tol) << "n " << n;
                    EXPECT_NEAR(enumerated.cov(k, l), b.cov(k, l), tol) << "n " << n;
                }
            }
            // UTPL-3D from the brute-force total covariance, eigenvalues by Eigen.
            double u3 = 0, uh = 0, uv = 0;
            ut::integrity::utpl(closed.cov.topLeftCorner<3, 3>(), 6.18, &u3, &uh, &uv);
            const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(b.cov.topLeftCorner(3, 3));
            const double tol_pl = 1e-6 * std::fmax(1.0, u3 * 1e-3);
            EXPECT_NEAR(u3, 6.18 * std::sqrt(eig.eigenvalues().maxCoeff()), tol_pl);
            const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig_h(b.cov.topLeftCorner(2, 2));
            EXPECT_NEAR(uh, 6.18 * std::sqrt(eig_h.eigenvalues().maxCoeff()), tol_pl);
            EXPECT_NEAR(uv, 6.18 * std::sqrt(b.cov(2, 2)), tol_pl);
        }
    }
}

TEST(Mixture, PruningReportsTheDroppedMass) {
    std::mt19937_64 rng(7);
    const Problem pr = random_problem(9, rng, false);
    std::vector<us::Vec> rows;
    sdk_inputs(pr, &rows);
    static us::StateRow states[us::kMaxSatellites][us::kNumStates];
    for (int i = 0; i < pr.n; ++i)
        for (int s = 0; s < us::kNumStates; ++s)
            states[i][s] = {rows[i], pr.w[i], pr.y[i] - pr.mu[i][s], pr.v[i][s], pr.p[i][s]};
    us::EnumerationInput ein;
    ein.num_sats = pr.n;
    ein.states = states;
    ein.noise_var = pr.noise_var.data();
    ein.prune_weight = 1e-3;
    ein.max_hypotheses = 100000000;
    us::MixtureResult pruned;
    ASSERT_TRUE(us::mixture_enumerate(ein, &pruned));
    // The dropped mass is what the brute force finds in the hypotheses the pruning skipped:
    // recompute it here as 1 - (mass of leaves whose every prefix weight is >= 1e-3).
    double kept = 0;
    long total = 1;
    for (int i = 0; i < pr.n; ++i) total *= kStates;
    std::vector<int> branching;
    for (int i = 0; i < pr.n; ++i) {
        int nz = 0;
        for (int s = 0; s < kStates; ++s) nz += pr.p[i][s] > 0;
        if (nz > 1) branching.push_back(i);
    }
    double fixed = 1;
    for (int i = 0; i < pr.n; ++i)
        if (std::find(branching.begin(), branching.end(), i) == branching.end())
            for (int s = 0; s < kStates; ++s)
                if (pr.p[i][s] > 0) fixed *= pr.p[i][s];
    for (long code = 0; code < total; ++code) {
        long c = code;
        double w = fixed;
        bool ok = true;
        std::vector<int> st(pr.n);
        for (int i = 0; i < pr.n; ++i) st[i] = static_cast<int>(c % kStates), c /= kStates;
        for (int i = 0; i < pr.n && ok; ++i)
            if (pr.p[i][st[i]] == 0) ok = false;
        if (!ok) continue;
        for (int b : branching) {
            w *= pr.p[b][st[b]];
            if (w < 1e-3) ok = false;
        }
        if (ok) kept += w;
    }
    EXPECT_GT(pruned.mass_dropped, 0.0);
    EXPECT_NEAR(pruned.mass_dropped, 1.0 - kept, 1e-9);
    EXPECT_LT(pruned.hypotheses, static_cast<uint64_t>(total));
}

}  // namespace
