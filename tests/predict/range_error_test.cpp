// The real-range-error rule of utrench-skymask --drive (range_error.hpp): the Sagnac term
// against an explicit rotation of the satellite into the frame of reception, and the
// consensus clock against hand-worked sets.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include <Eigen/Geometry>

#include "range_error.hpp"

namespace {

constexpr double kTolRange_m = 2e-3;  // the rotation's second-order terms are under 1 mm
constexpr double kTolClock_m = 1e-12;

// Rotate the satellite by the Earth's turn during the flight (tau = range / c, iterated),
// then take the plain distance: the definition the closed-form Sagnac term approximates.
double rotated_range_m(const Eigen::Vector3d &sat, const Eigen::Vector3d &rcv) {
    double range = (sat - rcv).norm();
    for (int i = 0; i < 5; ++i) {
        const double theta = 7.2921151467e-5 * range / 299792458.0;
        const Eigen::Vector3d turned = Eigen::AngleAxisd(-theta, Eigen::Vector3d::UnitZ()) * sat;
        range = (turned - rcv).norm();
    }
    return range;
}

TEST(RangeError, SagnacTermMatchesTheRotatedSatellite) {
    const Eigen::Vector3d berlin(3785108.11, 899901.49, 5037234.46);  // the drive's first true position
    const Eigen::Vector3d sats[] = {
        {14567933.92, 2809850.97, 21875628.07},  // a GPS satellite of the drive's first epoch
        {20.0e6, -15.0e6, 10.0e6},               // far to the west: a term of about 18 m
        {-5.0e6, 22.0e6, 12.0e6}};               // to the east: the other sign
    for (const auto &s : sats) {
        const double plain = (s - berlin).norm();
        const double expect = rotated_range_m(s, berlin);
        EXPECT_NEAR(ut::predict::geometric_range_m(s, berlin), expect, kTolRange_m);
        EXPECT_GT(std::fabs(expect - plain), 0.5);  // the test sees the term
    }
}

TEST(RangeError, ConsensusClockIsTheLargestAgreeingGroup) {
    double c = -1.0;
    // Three agree within 5 m, two NLOS ranges are long: the clock is the three's mean.
    ASSERT_TRUE(ut::predict::consensus_clock({100.0, 101.0, 102.0, 130.0, 180.0}, &c));
    EXPECT_NEAR(c, 101.0, kTolClock_m);
    // The group need not be the smallest values: two long ones outvote one.
    ASSERT_TRUE(ut::predict::consensus_clock({100.0, 130.0, 131.0}, &c));
    EXPECT_NEAR(c, 130.5, kTolClock_m);
    // Two groups of two: the one with the smaller value wins (NLOS only lengthens).
    ASSERT_TRUE(ut::predict::consensus_clock({33.0, 30.0, 12.0, 10.0}, &c));
    EXPECT_NEAR(c, 11.0, kTolClock_m);
    // The window is inclusive: 5 sees 0 and 10 (each of those sees only two), and the
    // clock is the mean of all three.
    ASSERT_TRUE(ut::predict::consensus_clock({0.0, 5.0, 10.0}, &c));
    EXPECT_NEAR(c, 5.0, kTolClock_m);
}

TEST(RangeError, NoConsensusWithoutTwoThatAgree) {
    double c = 42.0;
    EXPECT_FALSE(ut::predict::consensus_clock({}, &c));
    EXPECT_FALSE(ut::predict::consensus_clock({7.0}, &c));
    EXPECT_FALSE(ut::predict::consensus_clock({0.0, 20.0, 40.0}, &c));
    EXPECT_EQ(c, 42.0);
}

}  // namespace
