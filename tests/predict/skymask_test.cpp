// Skymasks on hand-built scenes against elevations worked out by hand: one wall, a
// courtyard, a street canyon; and on the canyon, the trench's LOS call and the skymask's
// agree everywhere, since the canyon is the trench.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "scene.hpp"
#include "skymask.hpp"
#include "urbantrench/ut.h"

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr double kTolDeg = 1e-9;

using ut::sim::Building;
using V2 = Eigen::Vector2d;

Building box(double x0, double y0, double x1, double y1, double h) {
    Building b;
    b.rings = {{V2(x0, y0), V2(x1, y0), V2(x1, y1), V2(x0, y1)}};
    b.height_m = h;
    return b;
}

double bin_az_deg(int k) { return k + 0.5; }

TEST(Skymask, SingleWallRisesAsTheCosineOfTheAzimuth) {
    // A wall 10 m north of the antenna, 20 m high, 4 km long; antenna 1.5 m up.
    const ut::sim::Scene scene({box(-2000, 10, 2000, 12, 20)});
    const auto mask = ut::sim::compute_skymask(scene, Eigen::Vector3d(0, 0, 1.5), 5000.0);
    EXPECT_FALSE(mask.inside_building);
    for (int k = 0; k < 360; ++k) {
        const double az = bin_az_deg(k) * kDeg;
        double expect = 0.0;
        if (std::cos(az) > 0.0) {
            const double s = 10.0 / std::cos(az);  // horizontal distance to the wall face
            if (std::fabs(s * std::sin(az)) <= 2000.0) expect = std::atan2(18.5, s) / kDeg;
        }
        EXPECT_NEAR(mask.el_deg[k], expect, kTolDeg) << "bin " << k;
    }
    EXPECT_NEAR(mask.el_deg[0], std::atan2(18.5, 10.0 / std::cos(0.5 * kDeg)) / kDeg, kTolDeg);
}

TEST(Skymask, CourtyardWallsSurroundTheAntenna) {
    // A 100 m block, 24 m high, with a 30 x 20 m courtyard; the antenna 5 m from its west wall.
    Building b = box(-50, -50, 50, 50, 24);
    b.rings.push_back({V2(-15, -10), V2(15, -10), V2(15, 10), V2(-15, 10)});
    const ut::sim::Scene scene({b});
    const Eigen::Vector3d p(-10, 2, 1.5);
    const auto mask = ut::sim::compute_skymask(scene, p, 500.0);
    ASSERT_FALSE(mask.inside_building);
    for (int k = 0; k < 360; ++k) {
        const double az = bin_az_deg(k) * kDeg;
        const double dx = std::sin(az), dy = std::cos(az);
        // Distance to the courtyard's rectangle along the ray: the nearest exit.
        double s = 1e9;
        if (dx > 0) s = std::min(s, (15 - p.x()) / dx);
        if (dx < 0) s = std::min(s, (-15 - p.x()) / dx);
        if (dy > 0) s = std::min(s, (10 - p.y()) / dy);
        if (dy < 0) s = std::min(s, (-10 - p.y()) / dy);
        EXPECT_NEAR(mask.el_deg[k], std::atan2(22.5, s) / kDeg, kTolDeg) << "bin " << k;
    }
    // Inside the building itself: everything masked.
    EXPECT_TRUE(ut::sim::compute_skymask(scene, Eigen::Vector3d(30, 30, 1.5)).inside_building);
}

struct Canyon {
    double street_az_deg = 30.0;
    double w_left_m = 9.0, w_right_m = 7.0, h_left_m = 22.0, h_right_m = 14.0;
    double offset_m = 1.2;  // antenna left of the axis
    double antenna_m = 1.5;
    // Blocks 6 km long either side of an axis through the origin, 40 m deep.
    ut::sim::Scene scene() const {
        const double a = street_az_deg * kDeg;
        const V2 along(std::sin(a), std::cos(a)), left(-std::cos(a), std::sin(a));
        auto block = [&](double from_m, double to_m, double h) {
            Building b;
            b.rings = {{along * -3000.0 + left * from_m, along * 3000.0 + left * from_m, along * 3000.0 + left * to_m,
                        along * -3000.0 + left * to_m}};
            b.height_m = h;
            return b;
        };
        return ut::sim::Scene({block(w_left_m, w_left_m + 40.0, h_left_m), block(-w_right_m - 40.0, -w_right_m, h_right_m)});
    }
    Eigen::Vector3d antenna() const {
        const double a = street_az_deg * kDeg;
        return {-std::cos(a) * offset_m, std::sin(a) * offset_m, antenna_m};
    }
};

TEST(Skymask, StreetCanyonMatchesTheTrenchBoundary) {
    const Canyon c;
    const auto mask = ut::sim::compute_skymask(c.scene(), c.antenna(), 6000.0);
    for (int k = 0; k < 360; ++k) {
        const double beta = (bin_az_deg(k) - c.street_az_deg) * kDeg;
        // sin(beta) > 0: the satellite is to the right; the right facade masks it.
        const double sb = std::sin(beta);
        const double w = sb > 0 ? c.w_right_m + c.offset_m : c.w_left_m - c.offset_m;
        const double h = (sb > 0 ? c.h_right_m : c.h_left_m) - c.antenna_m;
        const double s = w / std::fabs(sb);
        const double expect = s <= 3000.0 ? std::atan2(h, s) / kDeg : 0.0;
        EXPECT_NEAR(mask.el_deg[k], expect, kTolDeg) << "bin " << k;
    }
}

TEST(Skymask, TrenchAndSkymaskAgreeEverywhereInTheCanyon) {
    const Canyon c;
    const auto mask = ut::sim::compute_skymask(c.scene(), c.antenna(), 6000.0);
    const ut_trench t = {c.w_left_m, c.w_right_m, c.h_left_m, c.h_right_m};
    long agree = 0, total = 0, nlos = 0;
    for (int k = 0; k < 360; ++k)
        for (double el = 0.25; el < 90.0; el += 0.5) {
            const double az = bin_az_deg(k);
            // Azimuths nearly along the axis see the blocks' ends (3 km away), which the
            // infinite trench does not have.
            if (std::fabs(std::sin((az - c.street_az_deg) * kDeg)) < 0.004) continue;
            ut_classification cl;
            ASSERT_EQ(ut_classify(&t, c.street_az_deg, c.antenna_m, c.offset_m, az, el, &cl), UT_OK);
            const bool trench_los = cl.path == UT_PATH_LOS;
            const bool sky_los = ut::sim::skymask_los(mask, az, el);
            agree += trench_los == sky_los;
            nlos += !sky_los;
            ++total;
        }
    EXPECT_EQ(agree, total);
    EXPECT_GT(nlos, total / 5);  // the premise: the canyon hides a good part of the sky
}

TEST(Skymask, AgreesWithTheSimulatorsRayBlockTest) {
    // Random rays against a small city of boxes: a ray above the mask is never blocked by
    // Scene::blocked, one below it is (away from the bin's edges and the roofs' heights).
    std::vector<Building> city = {box(10, -5, 30, 25, 18), box(-40, 10, -12, 40, 35), box(-20, -60, 5, -25, 12),
                                  box(40, 30, 70, 60, 60)};
    const ut::sim::Scene scene(city);
    const Eigen::Vector3d p(0, 0, 1.5);
    const auto mask = ut::sim::compute_skymask(scene, p, 500.0);
    int checked = 0;
    for (int k = 0; k < 360; ++k) {
        const double az = bin_az_deg(k) * kDeg;
        const V2 d(std::sin(az), std::cos(az));
        for (const double delta : {-0.5, 0.5}) {
            const double el = mask.el_deg[k] + delta;
            if (el <= 0.0) continue;
            const bool blocked = scene.blocked(p, d, std::tan(el * kDeg), 0.0, 1000.0);
            EXPECT_EQ(blocked, delta < 0) << "bin " << k << " el " << el;
            ++checked;
        }
    }
    EXPECT_GT(checked, 400);
}

}  // namespace
