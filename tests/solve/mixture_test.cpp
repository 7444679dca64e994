// The O(n) closed form against a brute-force enumeration of all 3^n hypotheses written
// here from scratch (each hypothesis' WLS solved with dynamic Eigen matrices), and against
// the SDK's own enumeration, on random geometries and random probabilities, n <= 10.
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Dense>

#include "integrity/protection.hpp"
#include "solve/mixture.hpp"
#include "solve/synthetic.hpp"
#include "urbantrench/ut.h"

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

// Runs work in a child process whose alarm kills it if it does not return: an unbounded
// enumeration then fails the test instead of hanging it. The child sends back what work
// returns.
template <typename T, typename F>
bool run_bounded(F work, T *result) {
    int fds[2];
    if (pipe(fds) != 0) return false;
    const pid_t child = fork();
    if (child < 0) return false;
    if (child == 0) {
        close(fds[0]);
        alarm(60);
        const T value = work();
        const ssize_t written = write(fds[1], &value, sizeof value);
        _exit(written == static_cast<ssize_t>(sizeof value) ? 0 : 1);
    }
    close(fds[1]);
    const ssize_t got = read(fds[0], result, sizeof *result);
    close(fds[0]);
    int status = 0;
    waitpid(child, &status, 0);
    return got == static_cast<ssize_t>(sizeof *result) && WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

struct EnumerationCounts {
    bool ok;
    uint64_t solved, evaluated, row_updates;
    double mass_dropped;
};

// n satellites of a random sky, state s of satellite i with probability p(i, s).
template <typename P>
EnumerationCounts enumerate_sky(int n, double prune_weight, uint64_t max_hypotheses, P p) {
    std::mt19937_64 rng(64);
    const Problem pr = random_problem(n, rng, false);
    std::vector<us::Vec> rows;
    sdk_inputs(pr, &rows);
    static us::StateRow states[us::kMaxSatellites][us::kNumStates];
    for (int i = 0; i < n; ++i)
        for (int st = 0; st < us::kNumStates; ++st)
            states[i][st] = {rows[i], pr.w[i], pr.y[i] - pr.mu[i][st], pr.v[i][st], p(i, st)};
    us::EnumerationInput ein;
    ein.num_sats = n;
    ein.states = states;
    ein.noise_var = pr.noise_var.data();
    ein.prune_weight = prune_weight;
    ein.max_hypotheses = max_hypotheses;
    us::MixtureResult out;
    const bool ok = us::mixture_enumerate(ein, &out);
    return {ok, out.hypotheses, out.evaluated, out.row_updates, out.mass_dropped};
}

TEST(Mixture, EnumerationStopsAtTheCeilingWhateverTheConfiguration) {
    // 64 satellites of three states: 3^64 hypotheses, none pruned, no count limit.
    EnumerationCounts c{};
    ASSERT_TRUE(run_bounded(
        [] {
            return enumerate_sky(64, 0.0, UINT64_MAX, [](int, int st) { return st < 3 ? 1.0 / 3.0 : 0.0; });
        },
        &c))
        << "the enumeration did not return";
    ASSERT_TRUE(c.ok);
    EXPECT_EQ(c.evaluated, 65536u);  // the documented ceiling
    EXPECT_EQ(c.solved, c.evaluated);
    // The first leaf is 64 row updates deep, every later one at most 64 more.
    EXPECT_LE(c.row_updates, 64u * c.evaluated);
    EXPECT_GT(c.mass_dropped, 0.99);  // 65536 of 3^64 equal hypotheses kept
    // A smaller max_hypotheses still applies below the ceiling.
    const EnumerationCounts small =
        enumerate_sky(64, 0.0, 1000, [](int, int st) { return st < 3 ? 1.0 / 3.0 : 0.0; });
    EXPECT_EQ(small.evaluated, 1000u);
}

TEST(Mixture, SubtreesWithoutARetainedHypothesisAreNotWalked) {
    // 64 satellites of two equal states: every hypothesis weighs 2^-64, far below the
    // threshold, though each partial one down to depth 29 is heavier than it.
    EnumerationCounts c{};
    ASSERT_TRUE(run_bounded(
        [] {
            return enumerate_sky(64, std::ldexp(1.0, -30), UINT64_MAX,
                                 [](int, int st) { return st < 2 ? 0.5 : 0.0; });
        },
        &c))
        << "the enumeration did not return";
    EXPECT_FALSE(c.ok);  // nothing retained
    EXPECT_EQ(c.evaluated, 0u);
    EXPECT_EQ(c.row_updates, 0u);

    // One dominant state per satellite: the hypotheses with at most two minor states
    // (1 + 64 + 2016) weigh at least 0.999^62 0.001^2 = 9.4e-7; with three, at most 9.4e-10.
    ASSERT_TRUE(run_bounded(
        [] {
            return enumerate_sky(64, 5e-7, UINT64_MAX,
                                 [](int, int st) { return st == 0 ? 0.999 : st == 1 ? 0.001 : 0.0; });
        },
        &c))
        << "the enumeration did not return";
    ASSERT_TRUE(c.ok);
    EXPECT_EQ(c.evaluated, 1u + 64u + 2016u);
    EXPECT_LE(c.row_updates, 64u * c.evaluated);
    // The dropped mass is everything with three minor states or more.
    double kept = 0.0, choose = 1.0;
    for (int k = 0; k <= 2; ++k) {
        kept += choose * std::pow(0.999, 64 - k) * std::pow(0.001, k);
        choose = choose * (64 - k) / (k + 1);
    }
    EXPECT_NEAR(c.mass_dropped, 1.0 - kept, 1e-12);
}

TEST(Mixture, SolveWithEnumerationAt64SatellitesIsBounded) {
    ut_solver_config config = ut_solver_config_default();
    config.modes = UT_MODE_BIT(UT_MODE_PROBABILISTIC);
    config.mixture = UT_MIXTURE_ENUMERATION;
    config.max_hypotheses = UINT64_MAX;  // legal, as is a zero prune weight
    config.prune_weight = 0.0;
    struct Outcome {
        ut_status status;
        uint64_t hypotheses;
        double mass_dropped;
    } o{};
    ASSERT_TRUE(run_bounded(
        [&config] {
            static ut_epoch e;
            static ut_result r;
            ut_test::Scene sc;
            sc.lateral_offset_m = 1.0;
            std::vector<ut_test::SynthSat> sky;
            for (int i = 0; i < 64; ++i)
                sky.push_back({i % 2 ? UT_CONSTELLATION_GALILEO : UT_CONSTELLATION_GPS, i / 2 + 1,
                               std::fmod(137.5 * i, 360.0), 10.0 + 75.0 * ((i * 37) % 64) / 64.0});
            ut_test::make_epoch(sc, sky, &e);
            ut_solver *solver = nullptr;
            if (ut_solver_create(&config, nullptr, &solver) != UT_OK) return Outcome{UT_ERR_INTERNAL, 0, 0.0};
            ut_solve(solver, &e, &r);
            ut_solver_destroy(solver);
            const ut_solution &p = r.solutions[UT_MODE_PROBABILISTIC];
            return Outcome{p.status, r.hypotheses_evaluated, r.probability_mass_dropped};
        },
        &o))
        << "ut_solve did not return";
    // Whether so little retained mass still counts as a solution is the integrity checks'
    // call; what is bounded here is the work.
    EXPECT_NE(o.status, UT_ERR_INTERNAL);
    EXPECT_EQ(o.hypotheses, 65536u);
    EXPECT_GT(o.mass_dropped, 0.99);
}

}  // namespace
