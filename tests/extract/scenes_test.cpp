// Extraction on hand-built scenes whose answers are written out by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "urbantrench/extract/extract.hpp"
#include "scene.hpp"

using namespace ut_test;
namespace ux = ut::extract;

namespace {

constexpr double kTolWidthM = 1e-6;  // exact geometry: the casts are analytic
constexpr double kTolHeightM = 1e-9;

struct Scene {
    std::vector<SceneRoad> roads;
    std::vector<SceneBuilding> buildings;
};

std::vector<ArcRow> extract(const Scene &scene, ux::ExtractOptions opt = {}, ux::Summary *summary = nullptr) {
    TempDir dir;
    write_roads(dir.file("roads.gpkg"), scene.roads);
    write_buildings(dir.file("buildings.gpkg"), scene.buildings);
    opt.layers.roads_path = dir.file("roads.gpkg");
    opt.layers.buildings_path = dir.file("buildings.gpkg");
    opt.output_path = dir.file("map.gpkg");
    const ux::Summary s = ux::run_extraction(opt);
    if (summary) *summary = s;
    return read_arcs(opt.output_path);
}

// A straight 100 m street eastwards: left (north) facade 8 m from the centreline,
// 21 m high; right (south) facade 11 m away, 15 m high.
Scene straight_street() {
    Scene s;
    s.roads.push_back(SceneRoad{{{0, 0}, {100, 0}}});
    s.buildings.push_back(box(-20, 8, 120, 30, "21"));
    s.buildings.push_back(box(-20, -40, 120, -11, "15"));
    return s;
}

}  // namespace

TEST(ExtractScene, StraightStreetKnownWidthsAndHeights) {
    const auto rows = extract(straight_street());
    ASSERT_EQ(rows.size(), 1u);
    const ArcRow &a = rows[0];
    EXPECT_NEAR(a.length_m, 100.0, 1e-6);
    EXPECT_NEAR(a.w_left_m, 8.0, kTolWidthM);
    EXPECT_NEAR(a.h_left_m, 21.0, kTolHeightM);
    EXPECT_NEAR(a.w_right_m, 11.0, kTolWidthM);
    EXPECT_NEAR(a.h_right_m, 15.0, kTolHeightM);
    EXPECT_EQ(a.coverage_left, 1.0);
    EXPECT_EQ(a.coverage_right, 1.0);
    EXPECT_EQ(a.stations, 20);  // 100 m / 5 m
    EXPECT_EQ(a.stations_left, 20);
    EXPECT_EQ(a.h_left_source, "measured");
    EXPECT_EQ(a.h_right_source, "measured");
    EXPECT_EQ(a.name, "Test street");
    EXPECT_EQ(a.road_class, "residential");
    EXPECT_EQ(a.source_id, 1);
}

TEST(ExtractScene, ReversedStreetSwapsSides) {
    Scene s = straight_street();
    s.roads[0].pts = {{100, 0}, {0, 0}};  // westwards: left is now south
    const auto rows = extract(s);
    ASSERT_EQ(rows.size(), 1u);
    EXPECT_NEAR(rows[0].w_left_m, 11.0, kTolWidthM);
    EXPECT_NEAR(rows[0].h_left_m, 15.0, kTolHeightM);
    EXPECT_NEAR(rows[0].w_right_m, 8.0, kTolWidthM);
    EXPECT_NEAR(rows[0].h_right_m, 21.0, kTolHeightM);
}

TEST(ExtractScene, LTurnKeepsSidesAroundTheCorner) {
    // East 100 m, then north 100 m. Inner corner (left): a block 10 m from both legs,
    // 12 m high. Outer side (right): 12 m from both legs, 18 m high.
    Scene s;
    s.roads.push_back(SceneRoad{{{0, 0}, {100, 0}, {100, 100}}});
    s.buildings.push_back(box(-50, 10, 90, 150, "12"));
    s.buildings.push_back(box(-50, -150, 250, -12, "18"));
    s.buildings.push_back(box(112, -12, 250, 150, "18"));
    const auto rows = extract(s);
    ASSERT_EQ(rows.size(), 1u);
    const ArcRow &a = rows[0];
    EXPECT_NEAR(a.length_m, 200.0, 1e-6);
    EXPECT_NEAR(a.w_left_m, 10.0, kTolWidthM);
    EXPECT_NEAR(a.h_left_m, 12.0, kTolHeightM);
    EXPECT_NEAR(a.w_right_m, 12.0, kTolWidthM);
    EXPECT_NEAR(a.h_right_m, 18.0, kTolHeightM);
    // Left casts from the last 10 m before the corner pass beside the inner block's
    // corner (x in 90..100) and from the first 10 m after it too: 4 of 40 miss.
    EXPECT_EQ(a.stations, 40);
    EXPECT_EQ(a.stations_left, 36);
    EXPECT_EQ(a.stations_right, 40);
}

TEST(ExtractScene, GapOnOneSideGivesCoverageAndOpenSide) {
    // Left: two buildings with a 20 m gap (x 40..60): stations at 42.5..57.5 miss.
    // Right: nothing within 50 m.
    Scene s;
    s.roads.push_back(SceneRoad{{{0, 0}, {100, 0}}});
    s.buildings.push_back(box(-20, 8, 40, 30, "21"));
    s.buildings.push_back(box(60, 8, 120, 30, "21"));
    s.buildings.push_back(box(-20, -100, 120, -60, "30"));  // beyond the 50 m cast
    const auto rows = extract(s);
    ASSERT_EQ(rows.size(), 1u);
    EXPECT_DOUBLE_EQ(rows[0].coverage_left, 16.0 / 20.0);
    EXPECT_NEAR(rows[0].w_left_m, 8.0, kTolWidthM);
    EXPECT_EQ(rows[0].coverage_right, 0.0);
    EXPECT_EQ(rows[0].w_right_m, 50.0);
    EXPECT_EQ(rows[0].h_right_m, 0.0);
    EXPECT_EQ(rows[0].h_right_source, "none");
    EXPECT_EQ(rows[0].stations_right, 0);
}

TEST(ExtractScene, BuildingWithoutHeightGetsTheAreaMedian) {
    // Known heights in the area: 21 (hit on the left) and 25 (a building far away);
    // the right building has none, so it gets the median, 23 m, marked "default".
    Scene s;
    s.roads.push_back(SceneRoad{{{0, 0}, {100, 0}}});
    s.buildings.push_back(box(-20, 8, 120, 30, "21"));
    s.buildings.push_back(box(-20, -40, 120, -11));
    s.buildings.push_back(box(500, 500, 520, 520, "25"));
    auto rows = extract(s);
    ASSERT_EQ(rows.size(), 1u);
    EXPECT_NEAR(rows[0].h_right_m, 23.0, kTolHeightM);
    EXPECT_EQ(rows[0].h_right_source, "default");
    EXPECT_EQ(rows[0].h_left_source, "measured");

    ux::ExtractOptions opt;
    opt.layers.default_height_m = 7.0;
    rows = extract(s, opt);
    ASSERT_EQ(rows.size(), 1u);
    EXPECT_NEAR(rows[0].h_right_m, 7.0, kTolHeightM);
}

TEST(ExtractScene, NoKnownHeightFallsBackToTenMetres) {
    Scene s;
    s.roads.push_back(SceneRoad{{{0, 0}, {100, 0}}});
    s.buildings.push_back(box(-20, 8, 120, 30));
    const auto rows = extract(s);
    ASSERT_EQ(rows.size(), 1u);
    EXPECT_NEAR(rows[0].h_left_m, 10.0, kTolHeightM);
    EXPECT_EQ(rows[0].h_left_source, "default");
}

TEST(ExtractScene, LevelsTimesStoreyHeight) {
    Scene s;
    s.roads.push_back(SceneRoad{{{0, 0}, {100, 0}}});
    s.buildings.push_back(box(-20, 8, 120, 30, "", "5"));
    s.buildings.push_back(box(-20, -40, 120, -11, "12,5 m", "9"));  // a height beats levels
    auto rows = extract(s);
    ASSERT_EQ(rows.size(), 1u);
    EXPECT_NEAR(rows[0].h_left_m, 15.0, kTolHeightM);
    EXPECT_EQ(rows[0].h_left_source, "levels");
    EXPECT_NEAR(rows[0].h_right_m, 12.5, kTolHeightM);
    EXPECT_EQ(rows[0].h_right_source, "measured");

    ux::ExtractOptions opt;
    opt.layers.storey_height_m = 3.5;
    rows = extract(s, opt);
    EXPECT_NEAR(rows[0].h_left_m, 17.5, kTolHeightM);
}

TEST(ExtractScene, FeetHeightsAreConverted) {
    Scene s;
    s.roads.push_back(SceneRoad{{{0, 0}, {100, 0}}});
    s.buildings.push_back(box(-20, 8, 120, 30, "40'"));
    const auto rows = extract(s);
    EXPECT_NEAR(rows[0].h_left_m, 40 * 0.3048, kTolHeightM);
}

TEST(ExtractScene, InvalidPolygonIsRepairedAndCounted) {
    // A bow-tie (self-intersecting) footprint on the left: bottom edge y = 8, top edge
    // y = 28, joined by the two diagonals. GEOS makes it valid (two triangles meeting at
    // (50, 18)); the edge facing the road stays at y = 8 over its whole length.
    Scene s;
    s.roads.push_back(SceneRoad{{{0, 0}, {100, 0}}});
    s.buildings.push_back(SceneBuilding{{{-20, 8}, {120, 8}, {-20, 28}, {120, 28}}, "21", ""});
    s.buildings.push_back(box(-20, -40, 120, -11, "15"));
    ux::Summary sum;
    const auto rows = extract(s, {}, &sum);
    ASSERT_EQ(rows.size(), 1u);
    EXPECT_EQ(sum.warnings["building: invalid geometry (repaired)"], 1);
    EXPECT_NEAR(rows[0].w_left_m, 8.0, kTolWidthM);
    EXPECT_NEAR(rows[0].w_right_m, 11.0, kTolWidthM);
}

TEST(ExtractScene, DegeneratePolygonIsSkippedAndCounted) {
    Scene s = straight_street();
    s.buildings.push_back(SceneBuilding{{{30, 20}, {40, 20}, {30, 20}}, "5", ""});  // zero area
    ux::Summary sum;
    const auto rows = extract(s, {}, &sum);
    ASSERT_EQ(rows.size(), 1u);
    long skipped = 0;
    for (const auto &kv : sum.warnings)
        if (kv.first.find("building") == 0) skipped += kv.second;
    EXPECT_GE(skipped, 1);
    EXPECT_EQ(sum.buildings, 2u);
    EXPECT_NEAR(rows[0].w_left_m, 8.0, kTolWidthM);
}

TEST(ExtractScene, BuildingStraddlingTheRoadIsSkippedNotZeroWidth) {
    // A passage: a building over the road at x 40..60 holds 4 stations (42.5..57.5).
    Scene s = straight_street();
    s.buildings.push_back(box(40, -5, 60, 5, "20"));
    ux::Summary sum;
    const auto rows = extract(s, {}, &sum);
    ASSERT_EQ(rows.size(), 1u);
    EXPECT_EQ(rows[0].stations_inside, 4);
    EXPECT_EQ(sum.cast.stations_inside, 4);
    EXPECT_NEAR(rows[0].w_left_m, 8.0, kTolWidthM);
    EXPECT_NEAR(rows[0].w_right_m, 11.0, kTolWidthM);
    EXPECT_EQ(rows[0].stations_left, 16);
    EXPECT_DOUBLE_EQ(rows[0].coverage_left, 1.0);  // of the stations that were cast
}

TEST(ExtractScene, IntersectionSplitsIntoArcs) {
    // A cross: the east-west street and the north-south street share the vertex (50, 0).
    // A T: a third street ends on the north-south one at (50, 30), an interior vertex.
    Scene s;
    s.roads.push_back(SceneRoad{{{0, 0}, {50, 0}, {100, 0}}, "residential", "A", 10});
    s.roads.push_back(SceneRoad{{{50, -50}, {50, 0}, {50, 30}, {50, 60}}, "residential", "B", 20});
    s.roads.push_back(SceneRoad{{{50, 30}, {90, 30}}, "residential", "C", 30});
    s.buildings.push_back(box(60, 5, 80, 25, "10"));
    const auto rows = extract(s);
    ASSERT_EQ(rows.size(), 6u);  // A: 2, B: 3, C: 1
    std::vector<double> lengths;
    for (const auto &r : rows) lengths.push_back(r.length_m);
    // Arcs come by source id, then along the source.
    EXPECT_EQ(rows[0].name, "A");
    EXPECT_NEAR(lengths[0], 50, 1e-6);
    EXPECT_NEAR(lengths[1], 50, 1e-6);
    EXPECT_EQ(rows[2].name, "B");
    EXPECT_NEAR(lengths[2], 50, 1e-6);
    EXPECT_NEAR(lengths[3], 30, 1e-6);
    EXPECT_NEAR(lengths[4], 30, 1e-6);
    EXPECT_EQ(rows[5].name, "C");
    std::set<long long> ids;
    for (const auto &r : rows) ids.insert(r.arc_id);
    EXPECT_EQ(ids.size(), rows.size());
}

TEST(ExtractScene, RoadClassFilterKeepsOnlyListedClasses) {
    Scene s = straight_street();
    s.roads.push_back(SceneRoad{{{0, 50}, {100, 50}}, "footway", "Path", 2});
    auto rows = extract(s);
    ASSERT_EQ(rows.size(), 1u);
    ux::ExtractOptions opt;
    opt.layers.road_classes = {"footway"};
    rows = extract(s, opt);
    ASSERT_EQ(rows.size(), 1u);
    EXPECT_EQ(rows[0].name, "Path");
}

TEST(ExtractScene, SplitOnProfileCutsWhereTheWidthChanges) {
    // Left facade 8 m away for x < 50, 20 m away for x > 50; right side constant.
    Scene s;
    s.roads.push_back(SceneRoad{{{0, 0}, {100, 0}}});
    s.buildings.push_back(box(-20, 8, 50, 30, "21"));
    s.buildings.push_back(box(50, 20, 120, 40, "21"));
    s.buildings.push_back(box(-20, -40, 120, -11, "15"));
    auto rows = extract(s);
    ASSERT_EQ(rows.size(), 1u);
    ux::ExtractOptions opt;
    opt.cast.split_on_profile = true;
    rows = extract(s, opt);
    ASSERT_EQ(rows.size(), 2u);
    EXPECT_NEAR(rows[0].length_m, 50.0, 1e-6);
    EXPECT_NEAR(rows[1].length_m, 50.0, 1e-6);
    EXPECT_NEAR(rows[0].w_left_m, 8.0, kTolWidthM);
    EXPECT_NEAR(rows[1].w_left_m, 20.0, kTolWidthM);
    EXPECT_NEAR(rows[1].w_right_m, 11.0, kTolWidthM);
    EXPECT_NE(rows[0].arc_id, rows[1].arc_id);
    for (const auto &r : rows) EXPECT_NE(r.arc_id, 0);
}

TEST(ExtractScene, SameOutputForOneAndTwoThreads) {
    // A 6 x 6 grid of streets (40 m blocks, sharing a vertex at every crossing) with buildings of varying
    // size and height.
    Scene s;
    long long id = 1;
    for (int i = 0; i < 6; ++i) {
        SceneRoad ew{{}, "residential", "EW", id++}, ns{{}, "tertiary", "NS", id++};
        for (int k = 0; k < 6; ++k) {
            ew.pts.push_back({40.0 * k, 40.0 * i});
            ns.pts.push_back({40.0 * i, 40.0 * k});
        }
        s.roads.push_back(ew);
        s.roads.push_back(ns);
    }
    for (int i = 0; i < 5; ++i)
        for (int j = 0; j < 5; ++j) {
            const double m = 4.0 + (i * 3 + j) % 5;
            s.buildings.push_back(box(40.0 * i + m, 40.0 * j + m, 40.0 * (i + 1) - m - 1, 40.0 * (j + 1) - m,
                                      std::to_string(10 + 3 * ((i + 2 * j) % 7))));
        }
    ux::ExtractOptions one, two;
    one.cast.threads = 1;
    two.cast.threads = 2;
    const auto a = extract(s, one), b = extract(s, two);
    ASSERT_GT(a.size(), 50u);
    ASSERT_EQ(a.size(), b.size());
    for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].all_fields, b[i].all_fields) << "arc " << i;
}

TEST(ExtractScene, SameMapAndCountsWhateverTheReadThreads) {
    // 10 x 10 streets 48 m apart; 4 x 4 small buildings in each of the 81 blocks (1,296: more
    // than two chunks of footprints), among them some whose outline crosses itself (repaired),
    // some with unparsable or missing heights: every warning count has to add up across the
    // chunks, the side-by-side road and building reads and the id-range readers.
    Scene s;
    long long id = 1;
    for (int i = 0; i < 10; ++i) {
        SceneRoad ew{{}, "residential", "EW", id++}, ns{{}, "tertiary", "NS", id++};
        for (int k = 0; k < 10; ++k) {
            ew.pts.push_back({48.0 * k, 48.0 * i});
            ns.pts.push_back({48.0 * i, 48.0 * k});
        }
        s.roads.push_back(ew);
        s.roads.push_back(ns);
    }
    int n = 0;
    for (int bi = 0; bi < 9; ++bi)
        for (int bj = 0; bj < 9; ++bj)
            for (int u = 0; u < 4; ++u)
                for (int v = 0; v < 4; ++v, ++n) {
                    const double x0 = 48.0 * bi + 7.0 + 9.0 * u, y0 = 48.0 * bj + 7.0 + 9.0 * v;
                    const std::string h = n % 17 == 0 ? "tall" : n % 11 == 0 ? "" : std::to_string(6 + n % 23);
                    if (n % 29 == 0)  // a bow tie: invalid, repaired
                        s.buildings.push_back(
                            SceneBuilding{{{x0, y0}, {x0 + 7, y0 + 7}, {x0 + 7, y0}, {x0, y0 + 7}}, h, ""});
                    else
                        s.buildings.push_back(box(x0, y0, x0 + 7.0, y0 + 7.0, h));
                }
    ASSERT_GT(s.buildings.size(), 1024u);
    ux::ExtractOptions one, two, three;
    one.cast.threads = 1;
    two.cast.threads = 2;
    three.cast.threads = 3;
    three.layers.min_buildings_per_reader = 100;  // three id-range readers of the buildings layer
    ux::Summary sa, sb, sc;
    const auto a = extract(s, one, &sa), b = extract(s, two, &sb), c = extract(s, three, &sc);
    ASSERT_GT(a.size(), 150u);
    ASSERT_EQ(a.size(), b.size());
    ASSERT_EQ(a.size(), c.size());
    for (size_t i = 0; i < a.size(); ++i) {
        EXPECT_EQ(a[i].all_fields, b[i].all_fields) << "arc " << i;
        EXPECT_EQ(a[i].all_fields, c[i].all_fields) << "arc " << i;
    }
    EXPECT_GT(sa.warnings.at("building: invalid geometry (repaired)"), 0);
    EXPECT_GT(sa.warnings.at("building: unparsable height"), 0);
    for (const ux::Summary *o : {&sb, &sc}) {
        EXPECT_EQ(o->warnings, sa.warnings);
        EXPECT_EQ(o->buildings, sa.buildings);
        EXPECT_EQ(o->roads, sa.roads);
        EXPECT_EQ(o->building_height_sources, sa.building_height_sources);
        EXPECT_EQ(o->default_height_m, sa.default_height_m);
    }
}

TEST(CastArcs, ReadyGetsEveryProfileInOutputOrderAndItsErrorStopsTheCast) {
    // A comb: one 400 m street east and 40 teeth north off it, blocks of 10 m wide buildings
    // between the teeth; 3 threads, so that arcs finish out of order.
    std::vector<ux::Road> roads;
    ux::Road main_street;
    main_street.source_id = 1;
    main_street.road_class = "residential";
    for (int k = 0; k <= 40; ++k) main_street.points.push_back(ux::XY{10.0 * k, 0.0});
    roads.push_back(main_street);
    std::vector<ux::Building> buildings;
    for (int k = 0; k < 40; ++k) {
        ux::Road tooth;
        tooth.source_id = 100 + k;
        tooth.road_class = "service";
        tooth.points = {ux::XY{10.0 * k, 0.0}, ux::XY{10.0 * k, 30.0 + k}};
        roads.push_back(tooth);
        ux::Building b;
        b.source_id = 1000 + k;
        b.outer = {ux::XY{10.0 * k + 3, 6}, ux::XY{10.0 * k + 7, 6}, ux::XY{10.0 * k + 7, 20}, ux::XY{10.0 * k + 3, 20}};
        b.height_m = 10.0 + k;
        buildings.push_back(b);
    }
    const std::vector<ux::Arc> arcs = ux::split_roads(roads);
    ASSERT_GT(arcs.size(), 70u);
    ux::CastOptions opt;
    opt.threads = 3;
    std::vector<std::int64_t> handed;
    const std::vector<ux::ArcProfile> profiles =
        ux::cast_arcs(arcs, buildings, opt, nullptr, {}, [&](const ux::ArcProfile &ap) { handed.push_back(ap.arc.arc_id); });
    ASSERT_EQ(handed.size(), profiles.size());
    for (size_t i = 0; i < profiles.size(); ++i) EXPECT_EQ(handed[i], profiles[i].arc.arc_id) << i;
    opt.threads = 1;
    const std::vector<ux::ArcProfile> serial = ux::cast_arcs(arcs, buildings, opt);
    ASSERT_EQ(serial.size(), profiles.size());
    for (size_t i = 0; i < serial.size(); ++i) {
        EXPECT_EQ(serial[i].left.width_m, profiles[i].left.width_m) << i;
        EXPECT_EQ(serial[i].right.height_m, profiles[i].right.height_m) << i;
    }

    opt.threads = 3;
    size_t calls = 0;
    try {
        ux::cast_arcs(arcs, buildings, opt, nullptr, {}, [&](const ux::ArcProfile &) {
            if (++calls == 5) throw ux::Error("disk full");
        });
        ADD_FAILURE() << "the hand-over's error was swallowed";
    } catch (const ux::Error &e) {
        EXPECT_STREQ(e.what(), "disk full");
    }
    EXPECT_EQ(calls, 5u);
    opt.split_on_profile = true;  // the pieces' ids come at the end: no hand-over
    EXPECT_THROW(ux::cast_arcs(arcs, buildings, opt, nullptr, {}, [](const ux::ArcProfile &) {}), ux::Error);
}

TEST(ExtractScene, ReadErrorsAreTheSameWhateverTheThreads) {
    // With threads the roads are read beside the buildings; a failure of either is still the
    // one a serial read reports (the roads' first when both fail).
    TempDir dir;
    const Scene s = straight_street();
    write_roads(dir.file("roads.gpkg"), s.roads);
    write_buildings(dir.file("buildings.gpkg"), s.buildings);
    auto message = [&](const std::string &roads, const std::string &buildings, int threads) {
        ux::ExtractOptions opt;
        opt.layers.roads_path = roads;
        opt.layers.buildings_path = buildings;
        opt.output_path = dir.file("map.gpkg");
        opt.cast.threads = threads;
        try {
            ux::run_extraction(opt);
        } catch (const ux::Error &e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    const std::string roads = dir.file("roads.gpkg"), buildings = dir.file("buildings.gpkg");
    const std::string missing = dir.file("missing.gpkg");
    for (const auto &pair : {std::make_pair(missing, buildings), std::make_pair(roads, missing),
                             std::make_pair(missing, dir.file("also-missing.gpkg")),
                             std::make_pair(buildings, roads)}) {
        const std::string serial = message(pair.first, pair.second, 1);
        EXPECT_NE(serial, "no error");
        EXPECT_EQ(message(pair.first, pair.second, 2), serial);
        EXPECT_EQ(message(pair.first, pair.second, 4), serial);
    }
    EXPECT_NE(message(missing, dir.file("also-missing.gpkg"), 2).find("roads"), std::string::npos);
    EXPECT_FALSE(exists(dir.file("map.gpkg")));
}

TEST(ExtractScene, CoincidentWallsCountAsOneWallAsTallAsTheTallest) {
    // An outline 10 m high and a 30 m tower standing on the same street wall (y = 8).
    Scene s = straight_street();
    s.buildings[0] = box(-20, 8, 120, 30, "10");
    s.buildings.push_back(box(-20, 8, 120, 20, "30"));
    const auto rows = extract(s);
    ASSERT_EQ(rows.size(), 1u);
    EXPECT_NEAR(rows[0].w_left_m, 8.0, kTolWidthM);
    EXPECT_NEAR(rows[0].h_left_m, 30.0, kTolHeightM);
}

namespace {

struct OpeningRow {
    long long arc_id = 0, cross_arc_id = 0;
    std::string side, node;
    double start_m = 0, end_m = 0, width_m = 0;
};

// ut_openings read back with GDAL (a GeoPackage attributes table, so GDAL lists it as a layer).
std::vector<OpeningRow> read_openings(const std::string &path) {
    std::vector<OpeningRow> rows;
    GDALDataset *ds = static_cast<GDALDataset *>(
        GDALOpenEx(path.c_str(), GDAL_OF_VECTOR | GDAL_OF_READONLY, nullptr, nullptr, nullptr));
    if (!ds) return rows;
    if (OGRLayer *l = ds->GetLayerByName("ut_openings")) {
        for (auto &f : *l) {
            OpeningRow r;
            r.arc_id = f->GetFieldAsInteger64("arc_id");
            r.cross_arc_id = f->GetFieldAsInteger64("cross_arc_id");
            r.side = f->GetFieldAsString("side");
            r.node = f->GetFieldAsString("node");
            r.start_m = f->GetFieldAsDouble("start_m");
            r.end_m = f->GetFieldAsDouble("end_m");
            r.width_m = f->GetFieldAsDouble("width_m");
            rows.push_back(r);
        }
    }
    GDALClose(ds);
    return rows;
}

// The openings of one arc (found by its first vertex's name in the scene) on one side.
std::vector<OpeningRow> of(const std::vector<OpeningRow> &all, long long arc_id, const std::string &side) {
    std::vector<OpeningRow> out;
    for (const OpeningRow &o : all)
        if (o.arc_id == arc_id && o.side == side) out.push_back(o);
    return out;
}

// The scene's cross streets are exact lines of facades: the openings are where one street's
// facade line meets the other's, to float rounding (the map stores 17 digits).
constexpr double kTolOpeningM = 0.01;

struct Extracted {
    std::vector<ArcRow> arcs;
    std::vector<OpeningRow> openings;
};

ux::ExtractOptions with_openings() {
    ux::ExtractOptions opt;
    opt.openings.enabled = true;
    return opt;
}

Extracted extract_with_openings(const Scene &scene, ux::ExtractOptions opt = with_openings()) {
    TempDir dir;
    write_roads(dir.file("roads.gpkg"), scene.roads);
    write_buildings(dir.file("buildings.gpkg"), scene.buildings);
    opt.layers.roads_path = dir.file("roads.gpkg");
    opt.layers.buildings_path = dir.file("buildings.gpkg");
    opt.output_path = dir.file("map.gpkg");
    ux::run_extraction(opt);
    return {read_arcs(opt.output_path), read_openings(opt.output_path)};
}

}  // namespace

TEST(ExtractScene, CrossingOpensEachSideOverTheCrossStreet) {
    // An X at (100, 0): A eastwards (facades y = 8 and y = -10), B northwards (facades x = 94 and
    // x = 109). Four corner blocks, 20 m high.
    Scene s;
    s.roads.push_back(SceneRoad{{{0, 0}, {100, 0}, {200, 0}}, "residential", "A", 10});
    s.roads.push_back(SceneRoad{{{100, -100}, {100, 0}, {100, 100}}, "residential", "B", 20});
    s.buildings = {box(-20, 8, 94, 120, "20"), box(109, 8, 220, 120, "20"), box(-20, -120, 94, -10, "20"),
                   box(109, -120, 220, -10, "20")};
    const Extracted e = extract_with_openings(s);
    ASSERT_EQ(e.arcs.size(), 4u);  // A: west, east; B: south, north (arcs by source id, then along)
    const long long a_west = e.arcs[0].arc_id, a_east = e.arcs[1].arc_id;
    const long long b_south = e.arcs[2].arc_id, b_north = e.arcs[3].arc_id;
    ASSERT_EQ(e.openings.size(), 8u);  // two sides of four arcs
    // A's west arc ends at the node: both sides open from x = 94 to 109 (along = x).
    for (const char *side : {"left", "right"}) {
        const auto o = of(e.openings, a_west, side);
        ASSERT_EQ(o.size(), 1u) << side;
        EXPECT_NEAR(o[0].start_m, 94.0, kTolOpeningM);
        EXPECT_NEAR(o[0].end_m, 109.0, kTolOpeningM);
        EXPECT_NEAR(o[0].width_m, 15.0, kTolOpeningM);
        EXPECT_EQ(o[0].node, "last");
        EXPECT_EQ(o[0].cross_arc_id, std::string(side) == "left" ? b_north : b_south);
    }
    // A's east arc starts at the node: along = x - 100.
    for (const char *side : {"left", "right"}) {
        const auto o = of(e.openings, a_east, side);
        ASSERT_EQ(o.size(), 1u) << side;
        EXPECT_NEAR(o[0].start_m, -6.0, kTolOpeningM);
        EXPECT_NEAR(o[0].end_m, 9.0, kTolOpeningM);
        EXPECT_EQ(o[0].node, "first");
    }
    // B's south arc (northwards, left = west) ends at the node: A's facades y = -10 and 8 are
    // along 90 and 108.
    for (const char *side : {"left", "right"}) {
        const auto o = of(e.openings, b_south, side);
        ASSERT_EQ(o.size(), 1u) << side;
        EXPECT_NEAR(o[0].start_m, 90.0, kTolOpeningM);
        EXPECT_NEAR(o[0].end_m, 108.0, kTolOpeningM);
        EXPECT_EQ(o[0].cross_arc_id, std::string(side) == "left" ? a_west : a_east);
    }
    for (const char *side : {"left", "right"}) {
        const auto o = of(e.openings, b_north, side);
        ASSERT_EQ(o.size(), 1u) << side;
        EXPECT_NEAR(o[0].start_m, -10.0, kTolOpeningM);
        EXPECT_NEAR(o[0].end_m, 8.0, kTolOpeningM);
    }
}

TEST(ExtractScene, TJunctionOpensOnlyTheSideTheStemLeavesFrom) {
    // Main street eastwards along y = 0 (facades y = 8, y = -10), one block north along its
    // whole length; the stem southwards from (100, 0) (facades x = 94 and 109).
    Scene s;
    s.roads.push_back(SceneRoad{{{0, 0}, {100, 0}, {200, 0}}, "residential", "Main", 10});
    s.roads.push_back(SceneRoad{{{100, 0}, {100, -100}}, "residential", "Stem", 20});
    s.buildings = {box(-20, 8, 220, 120, "20"), box(-20, -120, 94, -10, "20"), box(109, -120, 220, -10, "20")};
    const Extracted e = extract_with_openings(s);
    ASSERT_EQ(e.arcs.size(), 3u);
    const long long west = e.arcs[0].arc_id, east = e.arcs[1].arc_id, stem = e.arcs[2].arc_id;
    EXPECT_TRUE(of(e.openings, west, "left").empty());  // the north block is unbroken
    EXPECT_TRUE(of(e.openings, east, "left").empty());
    const auto w = of(e.openings, west, "right"), r = of(e.openings, east, "right");
    ASSERT_EQ(w.size(), 1u);
    ASSERT_EQ(r.size(), 1u);
    EXPECT_NEAR(w[0].start_m, 94.0, kTolOpeningM);
    EXPECT_NEAR(w[0].end_m, 109.0, kTolOpeningM);
    EXPECT_NEAR(r[0].start_m, -6.0, kTolOpeningM);
    EXPECT_NEAR(r[0].end_m, 9.0, kTolOpeningM);
    // The stem runs south (left = east): the main street's facades y = 8 and -10 are along -8
    // and 10 on both of its sides.
    for (const char *side : {"left", "right"}) {
        const auto o = of(e.openings, stem, side);
        ASSERT_EQ(o.size(), 1u) << side;
        EXPECT_NEAR(o[0].start_m, -8.0, kTolOpeningM);
        EXPECT_NEAR(o[0].end_m, 10.0, kTolOpeningM);
        EXPECT_EQ(o[0].node, "first");
        EXPECT_EQ(o[0].cross_arc_id, std::string(side) == "left" ? east : west);
    }
    EXPECT_EQ(e.openings.size(), 4u);
}

TEST(ExtractScene, NoOpeningsByDefaultAndAStraightContinuationIsNone) {
    Scene s;
    // Two lines meeting end to end at 10 degrees: a continuation, not a cross street.
    s.roads.push_back(SceneRoad{{{0, 0}, {100, 0}}, "residential", "A", 10});
    s.roads.push_back(SceneRoad{{{100, 0}, {200, 17.6}}, "residential", "A", 11});
    s.buildings = {box(-20, 8, 220, 120, "20"), box(-20, -120, 220, -10, "20")};
    EXPECT_TRUE(extract_with_openings(s).openings.empty());
    const ux::ExtractOptions opt;  // the default: no openings
    Scene x;
    x.roads.push_back(SceneRoad{{{0, 0}, {100, 0}, {200, 0}}, "residential", "A", 10});
    x.roads.push_back(SceneRoad{{{100, -100}, {100, 0}, {100, 100}}, "residential", "B", 20});
    x.buildings = {box(-20, 8, 94, 120, "20"), box(109, 8, 220, 120, "20")};
    const Extracted e = extract_with_openings(x, opt);
    EXPECT_EQ(e.arcs.size(), 4u);
    EXPECT_TRUE(e.openings.empty());
}
