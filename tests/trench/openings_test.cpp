// ut_classify_with_openings on hand-built crossroads (X, T, offset junctions) against an
// independent ray trace through the scenes' buildings (tests/common/block_raytrace.hpp): the
// LOS/NLOS decision with the openings must agree with the trace where the plain trench
// (ut_classify) did not. The openings are written out by hand from each scene.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "common/block_raytrace.hpp"
#include "urbantrench/ut.h"

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRad = kPi / 180.0;
constexpr double kHeightM = 20.0;
constexpr double kAntennaM = 1.5;
constexpr double kFar = 400.0;  // the blocks reach this far: beyond every ray that matters

using ut_test::Block;

// A street arc of the scene: straight, from (x0, y0) with azimuth az_deg, its trench and its
// openings (along-track from (x0, y0)).
struct Street {
    double x0, y0, az_deg;
    ut_trench trench;
    std::vector<ut_opening> openings;
};

ut_opening opening(double start_m, double end_m, int side) {
    ut_opening o{};
    o.start_m = start_m;
    o.end_m = end_m;
    o.side = side;
    return o;
}

struct Tally {
    int total = 0, plain_agree = 0, openings_agree = 0;
};

// Receivers at along-track positions `alongs` and lateral offsets -2.7, 0.4, 3.1 m; satellites
// on a 5 deg grid of azimuth (0..355) and elevation (5..85). The positions are off the scenes'
// round numbers, so that no ray of the grid runs exactly along a wall or through a corner.
Tally compare(const std::vector<Block> &blocks, const Street &st, const std::vector<double> &alongs) {
    Tally t;
    const double sa = std::sin(st.az_deg * kRad), ca = std::cos(st.az_deg * kRad);
    for (double along : alongs)
        for (double lateral : {-2.7, 0.4, 3.1}) {
            // Left of the street direction (sin a, cos a) is (-cos a, sin a).
            const double x = st.x0 + along * sa - lateral * ca, y = st.y0 + along * ca + lateral * sa;
            for (int az = 0; az < 360; az += 5)
                for (int el = 5; el <= 85; el += 5) {
                    const bool truth = ut_test::blocks_los(blocks, x, y, kAntennaM, az * kRad, el * kRad);
                    ut_classification plain, with;
                    EXPECT_EQ(ut_classify(&st.trench, st.az_deg, kAntennaM, lateral, az, el, &plain), UT_OK);
                    EXPECT_EQ(ut_classify_with_openings(&st.trench, st.az_deg, kAntennaM, lateral, along,
                                                        st.openings.data(), st.openings.size(), az, el, &with),
                              UT_OK);
                    ++t.total;
                    t.plain_agree += (plain.path == UT_PATH_LOS) == truth;
                    t.openings_agree += (with.path == UT_PATH_LOS) == truth;
                }
        }
    return t;
}

void report(const char *scene, const Tally &t) {
    std::printf("%-34s %6d cases: plain trench agrees %6d (%.2f %%), with openings %6d (%.2f %%)\n", scene,
                t.total, t.plain_agree, 100.0 * t.plain_agree / t.total, t.openings_agree,
                100.0 * t.openings_agree / t.total);
}

// X: street A northwards along x = 0 (facades at x = -8 and x = +8), street B eastwards along
// y = 0 (facades at y = -10 and +10), four corner blocks. Arc A runs from (0, -200) to the node.
std::vector<Block> x_blocks() {
    return {{8, 10, kFar, kFar, kHeightM},
            {-kFar, 10, -8, kFar, kHeightM},
            {8, -kFar, kFar, -10, kHeightM},
            {-kFar, -kFar, -8, -10, kHeightM}};
}

Street x_arc_a() {
    // Both facade lines x = -8 (left) and x = +8 (right) are open where B's corridor crosses
    // them, y in [-10, 10]: along 190 .. 210.
    return {0, -200, 0, {8, 8, kHeightM, kHeightM}, {opening(190, 210, +1), opening(190, 210, -1)}};
}

std::vector<double> near(double node_m) {
    return {node_m - 14.7, node_m - 9.6, node_m - 6.3, node_m - 2.9, node_m - 0.2};
}

}  // namespace

TEST(ClassifyWithOpenings, CrossingAgreesWithTheRayTrace) {
    const Tally t = compare(x_blocks(), x_arc_a(), near(200));
    report("X crossing, arc ending at the node", t);
    EXPECT_GT(t.openings_agree, t.plain_agree);
    // The corridor of the rule is the scene's: exact up to rays that graze an edge.
    EXPECT_GE(t.openings_agree, t.total - t.total / 1000);
}

TEST(ClassifyWithOpenings, TJunctionAgreesWithTheRayTrace) {
    // Main street B eastwards along y = 0 (facades y = -10, +10), one block north of it along
    // its whole length; the stem A southwards from the node along x = 0 (facades x = -8, +8).
    const std::vector<Block> blocks = {{-kFar, 10, kFar, kFar, kHeightM},
                                       {-kFar, -kFar, -8, -10, kHeightM},
                                       {8, -kFar, kFar, -10, kHeightM}};
    // The main street's arc from (-200, 0) to the node: its right (south) facade line y = -10
    // opens onto the stem between x = -8 and +8 (along 192 .. 208); its left side is closed.
    const Street main = {-200, 0, 90, {10, 10, kHeightM, kHeightM}, {opening(192, 208, -1)}};
    const Tally tm = compare(blocks, main, near(200));
    report("T junction, main street", tm);
    EXPECT_GT(tm.openings_agree, tm.plain_agree);
    EXPECT_GE(tm.openings_agree, tm.total - tm.total / 1000);
    // The stem's arc from (0, -200) to the node: both sides open over the main street, y in
    // [-10, 10]; past y = 10 the block across the end stands where the trench has side facades
    // at the same height, which the rule's corridor wall at the opening's end stands for.
    const Street stem = {0, -200, 0, {8, 8, kHeightM, kHeightM}, {opening(190, 210, +1), opening(190, 210, -1)}};
    const Tally ts = compare(blocks, stem, near(200));
    report("T junction, stem", ts);
    EXPECT_GT(ts.openings_agree, ts.plain_agree);
    // What is left (about 4 %) is the block across the stem's end: satellites near the stem's
    // axis that it hides, which the trench (open along its axis) calls LOS with or without
    // openings, and rays it sends to a side facade past the node that meet that block first.
    EXPECT_GE(ts.openings_agree, ts.total * 95 / 100);
}

TEST(ClassifyWithOpenings, OffsetJunctionAgreesWithTheRayTrace) {
    // Main street B eastwards along y = 0 (facades y = -10, +10); a side street north at x = 0
    // (facades x = -7, +7), another south at x = 30 (facades x = 23, 37). The arc of B between
    // the two nodes runs from (0, 0) to (30, 0): left (north) open over x in [-7, 7], right
    // (south) over x in [23, 37].
    const std::vector<Block> blocks = {{-kFar, 10, -7, kFar, kHeightM},
                                       {7, 10, kFar, kFar, kHeightM},
                                       {-kFar, -kFar, 23, -10, kHeightM},
                                       {37, -kFar, kFar, -10, kHeightM}};
    const Street b = {0, 0, 90, {10, 10, kHeightM, kHeightM}, {opening(-7, 7, +1), opening(23, 37, -1)}};
    const Tally t = compare(blocks, b, {0.3, 5.2, 10.1, 15.4, 20.3, 25.6, 29.7});
    report("offset junction, arc between nodes", t);
    EXPECT_GT(t.openings_agree, t.plain_agree);
    // What is left (0.3 %) is low satellites seen down one side street from more than
    // UT_OPENING_MARGIN_M before its opening (the rule applies near a node only).
    EXPECT_GE(t.openings_agree, t.total * 995 / 1000);
}

TEST(ClassifyWithOpenings, FarFromTheNodeIsThePlainTrench) {
    // 10 m margin: at 25 m and more before the opening the result is ut_classify()'s bit for bit.
    const Street st = x_arc_a();
    for (double along : {0.0, 100.0, 179.0})
        for (int az = 0; az < 360; az += 15)
            for (int el = 0; el <= 90; el += 5) {
                ut_classification a, b;
                ASSERT_EQ(ut_classify(&st.trench, 0.0, kAntennaM, 1.0, az, el, &a), UT_OK);
                ASSERT_EQ(ut_classify_with_openings(&st.trench, 0.0, kAntennaM, 1.0, along, st.openings.data(),
                                                    st.openings.size(), az, el, &b),
                          UT_OK);
                EXPECT_EQ(a.path, b.path) << along << " " << az << " " << el;
                EXPECT_EQ(std::isnan(a.extra_path_m) ? 1 : 0, std::isnan(b.extra_path_m) ? 1 : 0);
                if (!std::isnan(a.extra_path_m)) {
                    EXPECT_EQ(a.extra_path_m, b.extra_path_m);
                }
                EXPECT_EQ(a.el_los_deg, b.el_los_deg);
                EXPECT_EQ(a.el_one_reflection_deg, b.el_one_reflection_deg);
                EXPECT_EQ(a.reflecting_side, b.reflecting_side);
            }
}

TEST(ClassifyWithOpenings, SatelliteDownTheCrossStreetIsLos) {
    // At the node of the X, a satellite due west at 10 deg: the plain trench blocks it (20 m
    // facades 8 m away), the cross street shows it.
    const Street st = x_arc_a();
    ut_classification plain, with;
    ASSERT_EQ(ut_classify(&st.trench, 0.0, kAntennaM, 0.0, 270.0, 10.0, &plain), UT_OK);
    ASSERT_EQ(ut_classify_with_openings(&st.trench, 0.0, kAntennaM, 0.0, 200.0, st.openings.data(), 2, 270.0, 10.0,
                                        &with),
              UT_OK);
    EXPECT_NE(plain.path, UT_PATH_LOS);
    EXPECT_EQ(with.path, UT_PATH_LOS);
    EXPECT_EQ(with.extra_path_m, 0.0);
    EXPECT_EQ(with.reflecting_side, 0);
    EXPECT_EQ(with.el_los_deg, plain.el_los_deg);
}

TEST(ClassifyWithOpenings, InvalidInputs) {
    const ut_trench t = {8, 8, 20, 20};
    ut_opening o = opening(190, 210, +1);
    ut_classification c;
    EXPECT_EQ(ut_classify_with_openings(nullptr, 0, 1.5, 0, 200, &o, 1, 270, 10, &c), UT_ERR_NULL_ARGUMENT);
    EXPECT_EQ(ut_classify_with_openings(&t, 0, 1.5, 0, 200, nullptr, 1, 270, 10, &c), UT_ERR_NULL_ARGUMENT);
    EXPECT_EQ(ut_classify_with_openings(&t, 0, 1.5, 0, 200, nullptr, 0, 270, 10, &c), UT_OK);
    EXPECT_EQ(ut_classify_with_openings(&t, 0, 1.5, 0, NAN, &o, 1, 270, 10, &c), UT_ERR_NOT_FINITE);
    EXPECT_EQ(ut_classify_with_openings(&t, 0, 1.5, 9.0, 200, &o, 1, 270, 10, &c), UT_ERR_ANTENNA_OUTSIDE_TRENCH);
    EXPECT_EQ(ut_classify_with_openings(&t, 0, 1.5, 0, 200, &o, UT_MAX_OPENINGS_PER_ARC + 1, 270, 10, &c),
              UT_ERR_OPENING_INVALID);
    ut_opening bad = o;
    bad.end_m = bad.start_m;
    EXPECT_EQ(ut_classify_with_openings(&t, 0, 1.5, 0, 200, &bad, 1, 270, 10, &c), UT_ERR_OPENING_INVALID);
    bad = o;
    bad.side = 0;
    EXPECT_EQ(ut_classify_with_openings(&t, 0, 1.5, 0, 200, &bad, 1, 270, 10, &c), UT_ERR_OPENING_INVALID);
    bad = o;
    bad.start_m = INFINITY;
    EXPECT_EQ(ut_classify_with_openings(&t, 0, 1.5, 0, 200, &bad, 1, 270, 10, &c), UT_ERR_NOT_FINITE);
    bad = o;
    bad.reserved[1] = 1.0;
    EXPECT_EQ(ut_classify_with_openings(&t, 0, 1.5, 0, 200, &bad, 1, 270, 10, &c), UT_ERR_STRUCT_VERSION);
    EXPECT_STRNE(ut_status_str(UT_ERR_OPENING_INVALID), "unknown status");
}
