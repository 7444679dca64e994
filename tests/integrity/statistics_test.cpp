// The SDK's own distribution functions against Boost.Math's.
#include <cmath>

#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/normal.hpp>
#include <gtest/gtest.h>

#include "integrity/statistics.hpp"

namespace {

TEST(IntegrityStatistics, NormalTailAndItsInverseMatchBoost) {
    const boost::math::normal n;
    for (double p : {0.4, 0.1, 1e-2, 1e-3, 1e-5, 1e-7, 1e-9, 1e-12, 1e-15}) {
        const double x = boost::math::quantile(boost::math::complement(n, p));
        EXPECT_NEAR(ut::integrity::normal_tail_inverse(p), x, 1e-9 * std::fabs(x) + 1e-12) << p;
        EXPECT_NEAR(ut::integrity::normal_tail(x) / p, 1.0, 1e-12) << p;
    }
    EXPECT_NEAR(ut::integrity::normal_tail_inverse(0.9), boost::math::quantile(boost::math::complement(n, 0.9)),
                1e-12);
    EXPECT_TRUE(std::isinf(ut::integrity::normal_tail_inverse(0.0)));
}

TEST(IntegrityStatistics, FastTailAndDensityMatchBoostAcrossTheRange) {
    const boost::math::normal n;
    double worst = 0.0;
    // Up to Q = 1e-300: beyond, the tail is subnormal and has fewer digits to compare.
    for (int i = -3700; i <= 3700; ++i) {
        const double x = i / 100.0 + 1e-3;  // off the grid points of the fit's own check
        double density = 0.0;
        const double q = ut::integrity::normal_tail_fast(x, &density);
        const double ref = boost::math::cdf(boost::math::complement(n, x));
        worst = std::fmax(worst, std::fabs(q / ref - 1.0));
        // exp(-x^2 / 2) carries the rounding of x^2 / 2 (up to 685 here): 1e-12 relative.
        EXPECT_NEAR(density / boost::math::pdf(n, x), 1.0, 1e-12) << x;
    }
    EXPECT_LT(worst, 1e-9);
    double density = 0.0;
    EXPECT_EQ(ut::integrity::normal_tail_fast(60.0, &density), 0.0);
    EXPECT_EQ(ut::integrity::normal_tail_fast(-60.0, &density), 1.0);
    EXPECT_TRUE(std::isnan(ut::integrity::normal_tail_fast(NAN, &density)));
}

TEST(IntegrityStatistics, ChiSquareQuantilesMatchBoostForEveryDegreeOfFreedom) {
    for (int dof = 1; dof <= 64; ++dof) {
        const boost::math::chi_squared chi(dof);
        for (double p : {0.05, 1e-3, 1e-5, 1e-7}) {
            const double q = boost::math::quantile(boost::math::complement(chi, p));
            EXPECT_NEAR(ut::integrity::chi2_upper_quantile(p, dof), q, 1e-8 * q) << dof << ' ' << p;
        }
    }
    EXPECT_TRUE(std::isnan(ut::integrity::chi2_upper_quantile(1e-3, 0)));
}

TEST(IntegrityStatistics, IncompleteGammaMatchesBoostInBothRegimes) {
    for (double a : {0.5, 1.0, 3.5, 16.0}) {
        for (double x : {0.01, 0.7, 2.0, 9.0, 40.0, 90.0}) {
            const boost::math::chi_squared chi(2.0 * a);
            EXPECT_NEAR(ut::integrity::gamma_p(a, x), boost::math::cdf(chi, 2.0 * x), 1e-13) << a << ' ' << x;
            const double q = boost::math::cdf(boost::math::complement(chi, 2.0 * x));
            EXPECT_NEAR(ut::integrity::gamma_q(a, x), q, 1e-12 * q + 1e-300) << a << ' ' << x;
        }
    }
}

}  // namespace
