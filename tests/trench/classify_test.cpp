// ut_classify against an independent brute-force ray trace between two walls
// (tests/common/wall_raytrace.hpp), hand-checked cases, and one test per status.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "common/wall_raytrace.hpp"
#include "urbantrench/ut.h"

namespace {

constexpr double kTolExtraPathM = 1e-9;
constexpr double kTolAngleDeg = 1e-7;
constexpr double kPi = 3.14159265358979323846;
constexpr double kRad = kPi / 180.0;

ut_test::Walls walls_of(const ut_trench &t) {
    return {t.w_left_m, t.w_right_m, t.h_left_m, t.h_right_m};
}

ut_test::TracedState trace(const ut_trench &t, double street_az_deg, double antenna_h_m, double offset_m,
                           double sat_az_deg, double sat_el_deg) {
    return ut_test::trace_state(walls_of(t), street_az_deg * kRad, antenna_h_m, offset_m, sat_az_deg * kRad,
                                sat_el_deg * kRad);
}

ut_classification classify_ok(const ut_trench &t, double street_az_deg, double antenna_h_m, double offset_m,
                              double sat_az_deg, double sat_el_deg) {
    ut_classification c;
    const ut_status s = ut_classify(&t, street_az_deg, antenna_h_m, offset_m, sat_az_deg, sat_el_deg, &c);
    EXPECT_EQ(s, UT_OK) << ut_status_str(s);
    return c;
}

// One random case: a trench, a street azimuth, an antenna height and offset, a satellite.
struct Case {
    ut_trench trench;
    double street_az_deg, antenna_h_m, offset_m, sat_az_deg, sat_el_deg;
    bool along_axis;  // exactly along the street: LOS by definition (a ray trace in floating point
                      // sees a horizontal ray meet a wall 1e16 m away)
};

class CaseGenerator {
  public:
    explicit CaseGenerator(uint64_t seed) : rng_(seed) {}

    Case next() {
        Case c{};
        c.trench.w_left_m = log_uniform(0.5, 80.0);
        c.trench.w_right_m = chance(0.5) ? c.trench.w_left_m : log_uniform(0.5, 80.0);
        c.trench.h_left_m = height();
        c.trench.h_right_m = chance(0.3) ? c.trench.h_left_m : height();
        c.antenna_h_m = uniform(0.0, 3.0);
        // Facades at, just below or just above the antenna.
        if (chance(0.05)) c.trench.h_left_m = c.antenna_h_m * uniform(0.0, 1.0);
        if (chance(0.05)) c.trench.h_right_m = c.antenna_h_m;
        const double span = c.trench.w_left_m + c.trench.w_right_m;
        c.offset_m = chance(0.3) ? 0.0 : -c.trench.w_right_m + span * uniform(0.001, 0.999);
        c.street_az_deg = uniform(-720.0, 720.0);
        const double r = uniform(0.0, 1.0);
        if (r < 0.05) {
            c.sat_az_deg = c.street_az_deg + (chance(0.5) ? 0.0 : 180.0);  // along the axis
            c.along_axis = true;
        } else if (r < 0.15) {
            c.sat_az_deg =
                c.street_az_deg + (chance(0.5) ? 0.0 : 180.0) + uniform(-1e-6, 1e-6);  // sin(beta) ~ 0
        } else {
            c.sat_az_deg = uniform(0.0, 360.0);
        }
        c.sat_el_deg = elevation(c);
        return c;
    }

  private:
    double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng_); }
    bool chance(double p) { return uniform(0.0, 1.0) < p; }
    double log_uniform(double lo, double hi) { return std::exp(uniform(std::log(lo), std::log(hi))); }
    double height() { return chance(0.1) ? 0.0 : uniform(0.0, 120.0); }

    // Uniform elevations, the exact ends of the range, and elevations just either side
    // of the grazing angles where the unfolded ray meets a wall top: tan(el) = h*a/D for
    // the unfolded distances D a path of up to two bounces crosses.
    double elevation(const Case &c) {
        const double r = uniform(0.0, 1.0);
        if (r < 0.4) return uniform(0.0, 90.0);
        if (r < 0.42) return chance(0.5) ? 0.0 : 90.0;
        const double beta_rad = (c.sat_az_deg - c.street_az_deg) * kRad;
        const double a = std::fabs(std::sin(beta_rad));
        const bool right = std::sin(beta_rad) > 0;
        const double wl = c.trench.w_left_m - c.offset_m, wr = c.trench.w_right_m + c.offset_m;
        const double ws = right ? wr : wl, wo = right ? wl : wr;
        const double hs = (right ? c.trench.h_right_m : c.trench.h_left_m) - c.antenna_h_m;
        const double ho = (right ? c.trench.h_left_m : c.trench.h_right_m) - c.antenna_h_m;
        const double grazes[][2] = {
            {hs, ws}, {ho, wo}, {hs, 2 * wo + ws}, {ho, 2 * ws + wo}, {hs, 3 * ws + 2 * wo}};
        const auto &g = grazes[std::uniform_int_distribution<int>(0, 4)(rng_)];
        if (g[0] <= 0) return uniform(0.0, 90.0);
        const double el_deg = std::atan(g[0] * a / g[1]) / kRad;
        const double nudge = (chance(0.5) ? 1.0 : -1.0) * std::pow(10.0, uniform(-6.0, -2.0));
        return std::min(90.0, std::max(0.0, el_deg + nudge));
    }

    std::mt19937_64 rng_;
};

TEST(Classify, AgreesWithBruteForceRayTraceOnRandomTrenches) {
    CaseGenerator gen(20261214);
    int counts[4] = {0, 0, 0, 0};
    constexpr int kCases = 200000;
    for (int i = 0; i < kCases; ++i) {
        const Case c = gen.next();
        ut_classification got;
        ASSERT_EQ(ut_classify(&c.trench, c.street_az_deg, c.antenna_h_m, c.offset_m, c.sat_az_deg,
                              c.sat_el_deg, &got),
                  UT_OK);
        const ut_test::TracedState want = c.along_axis ? ut_test::TracedState{0, 0.0, 0}
                                                       : trace(c.trench, c.street_az_deg, c.antenna_h_m,
                                                               c.offset_m, c.sat_az_deg, c.sat_el_deg);
        ASSERT_EQ(static_cast<int>(got.path), want.state)
            << "case " << i << " W " << c.trench.w_left_m << "/" << c.trench.w_right_m << " H "
            << c.trench.h_left_m << "/" << c.trench.h_right_m << " ha " << c.antenna_h_m << " d "
            << c.offset_m << " street " << c.street_az_deg << " az " << c.sat_az_deg << " el "
            << c.sat_el_deg;
        ++counts[want.state];
        if (want.state == 3) {
            EXPECT_TRUE(std::isnan(got.extra_path_m));
            EXPECT_EQ(got.reflecting_side, 0);
        } else {
            ASSERT_NEAR(got.extra_path_m, want.extra_path_m, kTolExtraPathM) << "case " << i;
            ASSERT_EQ(got.reflecting_side, want.last_bounce_side) << "case " << i;
        }
        ASSERT_LE(got.el_one_reflection_deg, got.el_los_deg);
        ASSERT_GE(got.el_one_reflection_deg, 0.0);
    }
    // The sample really covers every state.
    for (int s = 0; s < 4; ++s) EXPECT_GT(counts[s], kCases / 50) << "state " << s;
}

// Lowest elevation at which the traced path with `bounces` bounces exists, by bisection
// on the ray trace alone (valid where that set of elevations is an interval up to el_hi).
double lowest_traced_elevation_deg(const ut_trench &t, double street_az_deg, double antenna_h_m,
                                   double offset_m, double sat_az_deg, int bounces, double el_hi_deg) {
    const auto exists = [&](double el_deg) {
        const ut_test::SatDirection u =
            ut_test::street_frame_direction(street_az_deg * kRad, sat_az_deg * kRad, el_deg * kRad);
        return ut_test::trace_with_bounces(walls_of(t), antenna_h_m, offset_m, u, bounces).valid;
    };
    double lo = 0.0, hi = el_hi_deg;
    if (exists(lo)) return lo;
    for (int i = 0; i < 80; ++i) {
        const double mid = 0.5 * (lo + hi);
        (exists(mid) ? hi : lo) = mid;
    }
    return hi;
}

TEST(Classify, BoundaryElevationsMatchBisectionOfTheRayTrace) {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    for (int i = 0; i < 2000; ++i) {
        ut_trench t{2.0 + 40.0 * u01(rng), 2.0 + 40.0 * u01(rng), 5.0 + 60.0 * u01(rng),
                    5.0 + 60.0 * u01(rng)};
        const double antenna_h_m = 1.5;
        const double offset_m = (u01(rng) - 0.5) * 0.9 * std::min(t.w_left_m, t.w_right_m);
        const double street_az_deg = 360.0 * u01(rng);
        const double sat_az_deg = 360.0 * u01(rng);
        const ut_classification c = classify_ok(t, street_az_deg, antenna_h_m, offset_m, sat_az_deg, 45.0);
        // LOS holds for every elevation above el01.
        EXPECT_NEAR(c.el_los_deg,
                    lowest_traced_elevation_deg(t, street_az_deg, antenna_h_m, offset_m, sat_az_deg, 0, 90.0),
                    kTolAngleDeg);
        // With an opposite facade tall enough to reflect everything below el01, the
        // one-reflection paths fill [el12, el01].
        ut_trench tall = t;
        const bool right = std::sin((sat_az_deg - street_az_deg) * kRad) > 0;
        (right ? tall.h_left_m : tall.h_right_m) = 1000.0;
        const ut_classification ct =
            classify_ok(tall, street_az_deg, antenna_h_m, offset_m, sat_az_deg, 45.0);
        EXPECT_NEAR(ct.el_one_reflection_deg,
                    lowest_traced_elevation_deg(tall, street_az_deg, antenna_h_m, offset_m, sat_az_deg, 1,
                                                ct.el_los_deg),
                    kTolAngleDeg);
    }
}

// Symmetric street, antenna on the road surface so H' = H: W = 10 m, H = 20 m, the
// satellite perpendicular to the street on the right (a = |sin beta| = 1).
//   el01 = atan(20/10) = 63.434948823 deg, el12 = atan(20/30) = 33.690067526 deg,
//   el23 = atan(20/50) = 21.801409486 deg.
TEST(Classify, SymmetricStreetHandChecked) {
    const ut_trench t{10.0, 10.0, 20.0, 20.0};
    ut_classification c = classify_ok(t, 0.0, 0.0, 0.0, 90.0, 70.0);
    EXPECT_EQ(c.path, UT_PATH_LOS);
    EXPECT_EQ(c.extra_path_m, 0.0);
    EXPECT_EQ(c.reflecting_side, 0);
    EXPECT_NEAR(c.el_los_deg, 63.434948823, 1e-8);
    EXPECT_NEAR(c.el_one_reflection_deg, 33.690067526, 1e-8);

    // 45 deg: one reflection on the left facade, d1 = 2 * 10 * cos(45) = 14.142135624 m.
    c = classify_ok(t, 0.0, 0.0, 0.0, 90.0, 45.0);
    EXPECT_EQ(c.path, UT_PATH_ONE_REFLECTION);
    EXPECT_NEAR(c.extra_path_m, 14.142135624, 1e-8);
    EXPECT_EQ(c.reflecting_side, +1);

    // 25 deg (between el23 and el12): two reflections, left then right;
    // d2 = 2 * (10 + 10) * cos(25) = 36.252311481 m = 2 * d1 at the same elevation.
    c = classify_ok(t, 0.0, 0.0, 0.0, 90.0, 25.0);
    EXPECT_EQ(c.path, UT_PATH_TWO_REFLECTIONS);
    EXPECT_NEAR(c.extra_path_m, 36.252311481, 1e-8);
    EXPECT_NEAR(c.extra_path_m, 2.0 * (2.0 * 10.0 * std::cos(25.0 * kRad)), 1e-12);
    EXPECT_EQ(c.reflecting_side, -1);

    // Just above and below el23: two reflections, then blocked.
    EXPECT_EQ(classify_ok(t, 0.0, 0.0, 0.0, 90.0, 21.80141).path, UT_PATH_TWO_REFLECTIONS);
    EXPECT_EQ(classify_ok(t, 0.0, 0.0, 0.0, 90.0, 21.80140).path, UT_PATH_BLOCKED);
    c = classify_ok(t, 0.0, 0.0, 0.0, 90.0, 15.0);
    EXPECT_EQ(c.path, UT_PATH_BLOCKED);
    EXPECT_TRUE(std::isnan(c.extra_path_m));
}

// At 60 deg azimuth offset (a = sin 60 = 0.866025404), the boundaries follow el12 = atan(H a / (3W)).
TEST(Classify, ObliqueSatelliteHandChecked) {
    const ut_trench t{10.0, 10.0, 20.0, 20.0};
    const ut_classification c = classify_ok(t, 30.0, 0.0, 0.0, 270.0, 40.0);  // beta = 240: left side
    EXPECT_NEAR(c.el_los_deg, std::atan(20.0 * 0.8660254037844386 / 10.0) / kRad, 1e-9);  // 59.997 deg
    EXPECT_NEAR(c.el_one_reflection_deg, 29.999999999, 1e-6);  // atan(20*0.866/30) = 30.000 deg
    EXPECT_EQ(c.path, UT_PATH_ONE_REFLECTION);
    EXPECT_EQ(c.reflecting_side, -1);  // satellite on the left, reflection on the right facade
    EXPECT_NEAR(c.extra_path_m, 2.0 * 10.0 * std::cos(40.0 * kRad) * 0.8660254037844386, 1e-9);  // 13.268 m
}

TEST(Classify, SatelliteAlongStreetIsLos) {
    const ut_trench t{5.0, 5.0, 60.0, 60.0};
    for (double street : {0.0, 37.5, 90.0, 180.0, 271.0, -45.0}) {
        for (double flip : {0.0, 180.0, -180.0, 360.0}) {
            const ut_classification c = classify_ok(t, street, 1.5, 0.0, street + flip, 1.0);
            EXPECT_EQ(c.path, UT_PATH_LOS) << street << " " << flip;
            EXPECT_EQ(c.el_los_deg, 0.0);
        }
    }
}

TEST(Classify, FacadeAtOrBelowAntennaMasksNothing) {
    const ut_trench t{3.0, 3.0, 1.5, 1.0};
    EXPECT_EQ(classify_ok(t, 0.0, 1.5, 0.0, 90.0, 0.0).path, UT_PATH_LOS);
    EXPECT_EQ(classify_ok(t, 0.0, 1.5, 0.0, 270.0, 0.0).path, UT_PATH_LOS);
}

// The opposite roof (5 m) is lower than the reflection point at 40 deg (10 * tan 40 = 8.39 m):
// the signal passes over it, no reflection; the 20 m near facade blocks the direct path.
TEST(Classify, SignalPassesOverLowOppositeRoof) {
    const ut_trench t{10.0, 10.0, 5.0, 20.0};
    EXPECT_EQ(classify_ok(t, 0.0, 0.0, 0.0, 90.0, 40.0).path, UT_PATH_BLOCKED);
}

// d1 changes by -2 cos(el) a per metre moved toward the reflecting facade; d2 does not change.
TEST(Classify, LateralOffsetSensitivity) {
    const ut_trench t{10.0, 10.0, 20.0, 20.0};
    const ut_classification centre = classify_ok(t, 0.0, 0.0, 0.0, 90.0, 45.0);
    const ut_classification left = classify_ok(t, 0.0, 0.0, 1.0, 90.0, 45.0);
    ASSERT_EQ(centre.path, UT_PATH_ONE_REFLECTION);
    ASSERT_EQ(left.path, UT_PATH_ONE_REFLECTION);
    EXPECT_NEAR(left.extra_path_m - centre.extra_path_m, -2.0 * std::cos(45.0 * kRad), 1e-12);  // -1.414 m
    EXPECT_NEAR(left.extra_path_m, 2.0 * 9.0 * std::cos(45.0 * kRad), 1e-12);                   // 12.728 m

    const ut_classification two_c = classify_ok(t, 0.0, 0.0, 0.0, 90.0, 30.0);
    const ut_classification two_l = classify_ok(t, 0.0, 0.0, 2.5, 90.0, 30.0);
    ASSERT_EQ(two_c.path, UT_PATH_TWO_REFLECTIONS);
    ASSERT_EQ(two_l.path, UT_PATH_TWO_REFLECTIONS);
    EXPECT_NEAR(two_c.extra_path_m, two_l.extra_path_m, 1e-12);
}

TEST(Classify, ZenithIsLos) {
    const ut_trench t{1.0, 1.0, 100.0, 100.0};
    EXPECT_EQ(classify_ok(t, 12.0, 1.5, 0.0, 102.0, 90.0).path, UT_PATH_LOS);
}

// --- one test per status -----------------------------------------------------

class ClassifyInvalid : public ::testing::Test {
  protected:
    ut_trench t{10.0, 12.0, 20.0, 15.0};
    ut_classification out{};
    ut_classification sentinel{};
    void SetUp() override {
        std::memset(&sentinel, 0xA5, sizeof sentinel);
        out = sentinel;
    }
    ut_status run(const ut_trench *tr, double street, double ha, double off, double az, double el,
                  ut_classification *o) {
        return ut_classify(tr, street, ha, off, az, el, o);
    }
    void expect_untouched() { EXPECT_EQ(std::memcmp(&out, &sentinel, sizeof out), 0); }
};

TEST_F(ClassifyInvalid, NullPointers) {
    EXPECT_EQ(run(nullptr, 0, 1.5, 0, 90, 45, &out), UT_ERR_NULL_ARGUMENT);
    EXPECT_EQ(run(&t, 0, 1.5, 0, 90, 45, nullptr), UT_ERR_NULL_ARGUMENT);
    expect_untouched();
}

TEST_F(ClassifyInvalid, NonFiniteNumbers) {
    const double bad[] = {NAN, INFINITY, -INFINITY};
    for (double b : bad) {
        for (int field = 0; field < 9; ++field) {
            ut_trench tr = t;
            double v[5] = {0.0, 1.5, 0.0, 90.0, 45.0};
            if (field < 4) {
                (&tr.w_left_m)[field] = b;
            } else {
                v[field - 4] = b;
            }
            EXPECT_EQ(run(&tr, v[0], v[1], v[2], v[3], v[4], &out), UT_ERR_NOT_FINITE) << field;
        }
    }
    expect_untouched();
}

TEST_F(ClassifyInvalid, WidthNotPositive) {
    for (double w : {0.0, -1.0, -1e-300}) {
        ut_trench a = t, b = t;
        a.w_left_m = w;
        b.w_right_m = w;
        EXPECT_EQ(run(&a, 0, 1.5, 0, 90, 45, &out), UT_ERR_WIDTH_NOT_POSITIVE);
        EXPECT_EQ(run(&b, 0, 1.5, 0, 90, 45, &out), UT_ERR_WIDTH_NOT_POSITIVE);
    }
    expect_untouched();
}

TEST_F(ClassifyInvalid, HeightNegative) {
    ut_trench a = t, b = t;
    a.h_left_m = -0.1;
    b.h_right_m = -1e-12;
    EXPECT_EQ(run(&a, 0, 1.5, 0, 90, 45, &out), UT_ERR_HEIGHT_NEGATIVE);
    EXPECT_EQ(run(&b, 0, 1.5, 0, 90, 45, &out), UT_ERR_HEIGHT_NEGATIVE);
    expect_untouched();
}

TEST_F(ClassifyInvalid, ElevationOutOfRange) {
    EXPECT_EQ(run(&t, 0, 1.5, 0, 90, -1e-9, &out), UT_ERR_ELEVATION_OUT_OF_RANGE);
    EXPECT_EQ(run(&t, 0, 1.5, 0, 90, 90.000001, &out), UT_ERR_ELEVATION_OUT_OF_RANGE);
    expect_untouched();
}

TEST_F(ClassifyInvalid, AntennaOutsideTrench) {
    EXPECT_EQ(run(&t, 0, 1.5, 10.0, 90, 45, &out), UT_ERR_ANTENNA_OUTSIDE_TRENCH);   // on the left facade
    EXPECT_EQ(run(&t, 0, 1.5, -12.0, 90, 45, &out), UT_ERR_ANTENNA_OUTSIDE_TRENCH);  // on the right facade
    EXPECT_EQ(run(&t, 0, 1.5, 25.0, 90, 45, &out), UT_ERR_ANTENNA_OUTSIDE_TRENCH);
    expect_untouched();
    EXPECT_EQ(run(&t, 0, 1.5, 9.999, 90, 45, &out), UT_OK);
}

TEST(Status, EveryCodeHasItsOwnDescription) {
    const ut_status all[] = {UT_OK,
                             UT_ERR_NULL_ARGUMENT,
                             UT_ERR_NOT_FINITE,
                             UT_ERR_WIDTH_NOT_POSITIVE,
                             UT_ERR_HEIGHT_NEGATIVE,
                             UT_ERR_ELEVATION_OUT_OF_RANGE,
                             UT_ERR_ANTENNA_OUTSIDE_TRENCH};
    for (size_t i = 0; i < sizeof all / sizeof all[0]; ++i) {
        for (size_t j = i + 1; j < sizeof all / sizeof all[0]; ++j) {
            EXPECT_STRNE(ut_status_str(all[i]), ut_status_str(all[j]));
        }
        EXPECT_STRNE(ut_status_str(all[i]), "unknown status");
    }
    EXPECT_STREQ(ut_status_str(static_cast<ut_status>(555)), "unknown status");
}

}  // namespace
