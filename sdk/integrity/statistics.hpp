// Distribution functions the integrity monitor needs: the Gaussian tail and its inverse,
// the chi-square quantile. The SDK links only Eigen and SQLite, so they are written here;
// tests/solve/integrity_statistics_test.cpp checks them against Boost.Math.
#pragma once

namespace ut::integrity {

// Q(x) = P(N(0,1) > x).
double normal_tail(double x);

// Q^-1(p) for p in (0, 1): the x with Q(x) = p. Relative error below 1e-12 in p.
double normal_tail_inverse(double p);

// The regularised lower incomplete gamma function P(a, x), a > 0, x >= 0.
double gamma_p(double a, double x);

// Q(a, x) = 1 - P(a, x), computed directly where it is small.
double gamma_q(double a, double x);

// The q with P(chi2(dof) <= q) = 1 - p_upper, dof >= 1, p_upper in (0, 1).
double chi2_upper_quantile(double p_upper, int dof);

}  // namespace ut::integrity
