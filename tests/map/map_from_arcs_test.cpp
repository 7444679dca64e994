// ut_map_from_arcs: a map from the caller's arcs answers as ut_map_open on a GeoPackage of
// the same arcs (written by the tests' own SQLite writer), its nearest arc agrees with the
// brute-force search, it survives the caller freeing its arrays, and every bad arc is refused
// with its status.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "map/gpkg_test_writer.hpp"
#include "map/map_bruteforce.hpp"
#include "map/map_test_util.hpp"
#include "urbantrench/ut.h"

namespace {

constexpr double kLat = 60.1699, kLon = 24.9384;

using ut_test::to_ut_arcs;

std::vector<ut_test::TestArc> city() {
    std::vector<ut_test::TestArc> arcs = ut_test::random_arcs(300, 11, kLat, kLon, 800.0);
    // A repeated vertex (dropped by both readers) and a reversed id order.
    arcs[5].points.insert(arcs[5].points.begin() + 1, arcs[5].points[1]);
    std::reverse(arcs.begin(), arcs.end());
    return arcs;
}

std::string temp_path(const char *name) {
    return ::testing::TempDir() + name;
}

TEST(MapFromArcs, AnswersAsTheGeoPackageOfTheSameArcs) {
    const std::vector<ut_test::TestArc> arcs = city();
    const std::string path = temp_path("from_arcs_city.gpkg");
    ASSERT_EQ(ut_test::write_test_map(path, arcs), "");
    ut_map *file_map = nullptr, *arcs_map = nullptr;
    ASSERT_EQ(ut_map_open(path.c_str(), &file_map), UT_OK);
    {
        std::vector<std::vector<double>> storage;
        const std::vector<ut_arc> u = to_ut_arcs(arcs, &storage);
        ASSERT_EQ(ut_map_from_arcs(u.data(), u.size(), &arcs_map), UT_OK);
        for (auto &v : storage) std::fill(v.begin(), v.end(), NAN);  // the map holds its own copy
    }
    ut_map_info fi, ai;
    ASSERT_EQ(ut_map_info_get(file_map, &fi), UT_OK);
    ASSERT_EQ(ut_map_info_get(arcs_map, &ai), UT_OK);
    EXPECT_EQ(ai.num_arcs, 300);
    // The file says which layout minor wrote it (the test writer's 1.0); arcs have the SDK's.
    EXPECT_EQ(fi.layout_version_minor, 0);
    EXPECT_GE(ai.layout_version_minor, 0);
    ai.layout_version_minor = fi.layout_version_minor;
    EXPECT_EQ(std::memcmp(&fi, &ai, sizeof fi), 0);
    const ut_test::BruteForce brute(arcs);
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> pos(-900.0, 900.0), unit(0.0, 1.0);
    int matched = 0;
    for (int q = 0; q < 400; ++q) {
        const double lat = kLat + ut_test::north_deg(kLat, pos(rng)), lon = kLon + ut_test::east_deg(kLat, pos(rng));
        const double heading = q % 2 ? NAN : 360.0 * unit(rng);
        ut_match fm[6], am[6];
        std::memset(fm, 0, sizeof fm);
        std::memset(am, 0, sizeof am);
        size_t fc = 99, ac = 77;
        const ut_status fs = ut_map_candidates(file_map, lat, lon, heading, 60.0, fm, 6, &fc);
        const ut_status as = ut_map_candidates(arcs_map, lat, lon, heading, 60.0, am, 6, &ac);
        ASSERT_EQ(fs, as);
        ASSERT_EQ(fc, ac);
        EXPECT_EQ(std::memcmp(fm, am, sizeof(ut_match) * ac), 0) << "query " << q;
        if (as != UT_OK || !std::isnan(heading)) continue;
        // Without a heading the best arc is the nearest one, as the brute force finds it.
        const std::vector<ut_test::BruteArcResult> b = brute.evaluate(lat, lon, heading, 60.0);
        double best = HUGE_VAL;
        for (const auto &r : b) best = std::min(best, r.distance_m);
        EXPECT_NEAR(am[0].distance_m, best, 1e-4) << "query " << q;
        ++matched;
    }
    EXPECT_GT(matched, 50);
    ut_map_close(file_map);
    ut_map_close(arcs_map);
}

TEST(MapFromArcs, SolverUsesItAsAFileMap) {
    const std::vector<ut_test::TestArc> arcs = city();
    std::vector<std::vector<double>> storage;
    const std::vector<ut_arc> u = to_ut_arcs(arcs, &storage);
    ut_map *map = nullptr;
    ASSERT_EQ(ut_map_from_arcs(u.data(), u.size(), &map), UT_OK);
    ut_solver *s = nullptr;
    ASSERT_EQ(ut_solver_create(nullptr, map, &s), UT_OK);
    ut_solver_destroy(s);
    ut_map_close(map);
}

TEST(MapFromArcs, RefusesBadArcs) {
    ut_test::TestArc good;
    good.arc_id = 1;
    good.points = {{kLon, kLat}, {kLon + 0.001, kLat + 0.0005}, {kLon + 0.002, kLat}};
    std::vector<std::vector<double>> storage;
    const ut_arc base = to_ut_arcs({good}, &storage)[0];
    ut_map *map = reinterpret_cast<ut_map *>(&storage);  // must be reset to NULL on failure
    EXPECT_EQ(ut_map_from_arcs(&base, 1, nullptr), UT_ERR_NULL_ARGUMENT);
    EXPECT_EQ(ut_map_from_arcs(nullptr, 1, &map), UT_ERR_NULL_ARGUMENT);
    EXPECT_EQ(map, nullptr);
    EXPECT_EQ(ut_map_from_arcs(nullptr, 0, &map), UT_ERR_MAP_EMPTY);
    EXPECT_EQ(ut_map_from_arcs(&base, 0, &map), UT_ERR_MAP_EMPTY);

    const auto expect = [&](ut_status want, const ut_arc &a, const char *what) {
        ut_map *m = reinterpret_cast<ut_map *>(&storage);
        EXPECT_EQ(ut_map_from_arcs(&a, 1, &m), want) << what;
        EXPECT_EQ(m, nullptr) << what;
    };
    ut_arc a = base;
    a.lon_lat_deg = nullptr;
    expect(UT_ERR_NULL_ARGUMENT, a, "no vertices");
    a = base, a.reserved0 = 1, expect(UT_ERR_STRUCT_VERSION, a, "reserved0");
    a = base, a.reserved[1] = 0.5, expect(UT_ERR_STRUCT_VERSION, a, "reserved");
    a = base, a.trench.w_left_m = 0.0, expect(UT_ERR_MAP_CORRUPT, a, "width 0");
    a = base, a.trench.w_right_m = INFINITY, expect(UT_ERR_MAP_CORRUPT, a, "width inf");
    a = base, a.trench.h_left_m = -1.0, expect(UT_ERR_MAP_CORRUPT, a, "height < 0");
    a = base, a.trench.h_right_m = NAN, expect(UT_ERR_MAP_CORRUPT, a, "height NaN");
    a = base, a.coverage_left = 1.5, expect(UT_ERR_MAP_CORRUPT, a, "coverage > 1");
    a = base, a.coverage_right = NAN, expect(UT_ERR_MAP_CORRUPT, a, "coverage NaN");
    a = base, a.h_right_spread_m = -0.1, expect(UT_ERR_MAP_CORRUPT, a, "spread < 0");
    a = base, a.num_vertices = 1, expect(UT_ERR_MAP_CORRUPT, a, "one vertex");
    a = base, a.num_vertices = 0, expect(UT_ERR_MAP_CORRUPT, a, "no vertex");

    std::vector<double> v = storage[0];
    a = base;
    a.lon_lat_deg = v.data();
    v[2] = 181.0, expect(UT_ERR_MAP_CORRUPT, a, "longitude 181");
    v[2] = storage[0][2], v[3] = NAN, expect(UT_ERR_MAP_CORRUPT, a, "latitude NaN");
    v[3] = 90.5, expect(UT_ERR_MAP_CORRUPT, a, "latitude 90.5");
    const std::vector<double> same = {kLon, kLat, kLon, kLat, kLon, kLat};
    a.lon_lat_deg = same.data(), a.num_vertices = 3, expect(UT_ERR_MAP_CORRUPT, a, "one distinct vertex");
    const std::vector<double> long_segment = {kLon, kLat, kLon, kLat + 0.06};  // 6.7 km
    a.lon_lat_deg = long_segment.data(), a.num_vertices = 2, expect(UT_ERR_MAP_CORRUPT, a, "6.7 km segment");
    std::vector<double> many;
    for (int i = 0; i < 10001; ++i) many.push_back(kLon + 1e-6 * i), many.push_back(kLat);
    a.lon_lat_deg = many.data(), a.num_vertices = 10001, expect(UT_ERR_MAP_CORRUPT, a, "10,001 vertices");
    a.num_vertices = 10000;
    ut_map *m = nullptr;
    EXPECT_EQ(ut_map_from_arcs(&a, 1, &m), UT_OK) << "10,000 vertices";
    ut_map_close(m);

    ut_arc two[2] = {base, base};
    m = reinterpret_cast<ut_map *>(&storage);
    EXPECT_EQ(ut_map_from_arcs(two, 2, &m), UT_ERR_MAP_CORRUPT) << "one arc_id twice";
    EXPECT_EQ(m, nullptr);
    two[1].arc_id = 2;
    ASSERT_EQ(ut_map_from_arcs(two, 2, &m), UT_OK);
    ut_map_info info;
    ASSERT_EQ(ut_map_info_get(m, &info), UT_OK);
    EXPECT_EQ(info.num_arcs, 2);
    EXPECT_EQ(info.layout_version_major, 1);
    ut_map_close(m);
}

// ut_map_from_arcs_in: the same map in the caller's memory, at the size its query gives,
// whatever the memory's alignment; answers memcmp-equal to the GeoPackage's of the same arcs.
TEST(MapFromArcs, InCallerMemoryAnswersAsTheGeoPackage) {
    const std::vector<ut_test::TestArc> arcs = city();
    const std::string path = temp_path("from_arcs_in_city.gpkg");
    ASSERT_EQ(ut_test::write_test_map(path, arcs), "");
    ut_map *file_map = nullptr;
    ASSERT_EQ(ut_map_open(path.c_str(), &file_map), UT_OK);
    std::vector<std::vector<double>> storage;
    const std::vector<ut_arc> u = to_ut_arcs(arcs, &storage);
    size_t need = 0;
    ASSERT_EQ(ut_map_from_arcs_memory_size(u.data(), u.size(), &need), UT_OK);
    EXPECT_GT(need, 300u * 100u);
    for (size_t misalign : {size_t{0}, size_t{1}, size_t{7}, size_t{8}, size_t{15}}) {
        std::vector<unsigned char> block(need + 64, 0xEE);
        unsigned char *start = block.data() + (16 - reinterpret_cast<uintptr_t>(block.data()) % 16) % 16 + misalign;
        ut_map *m = nullptr;
        ASSERT_EQ(ut_map_from_arcs_in(u.data(), u.size(), start, need, &m), UT_OK) << misalign;
        ASSERT_GE(reinterpret_cast<unsigned char *>(m), start);
        for (size_t i = 0; i < misalign + 16 + 0u && start + need + i < block.data() + block.size(); ++i)
            ASSERT_EQ(start[need + i], 0xEE) << "written past the size asked for";
        ut_map_region region{};
        ASSERT_EQ(ut_map_region_get(m, &region), UT_OK);
        EXPECT_EQ(region.memory_bytes, need);
        ut_map_info fi, mi;
        ASSERT_EQ(ut_map_info_get(file_map, &fi), UT_OK);
        ASSERT_EQ(ut_map_info_get(m, &mi), UT_OK);
        mi.layout_version_minor = fi.layout_version_minor;  // the writer's minor against the SDK's
        EXPECT_EQ(std::memcmp(&fi, &mi, sizeof fi), 0);
        std::mt19937_64 rng(42 + misalign);
        std::uniform_real_distribution<double> off(-900.0, 900.0), hd(0.0, 360.0);
        for (int q = 0; q < 1500; ++q) {
            const double lat = kLat + ut_test::north_deg(kLat, off(rng));
            const double lon = kLon + ut_test::east_deg(kLat, off(rng));
            const double heading = q % 3 == 0 ? NAN : hd(rng);
            ut_match fm[6], am[6];
            size_t fc = 0, ac = 0;
            const ut_status fs = ut_map_candidates(file_map, lat, lon, heading, 60.0, fm, 6, &fc);
            const ut_status as = ut_map_candidates(m, lat, lon, heading, 60.0, am, 6, &ac);
            ASSERT_EQ(fs, as) << q;
            ASSERT_EQ(fc, ac) << q;
            ASSERT_EQ(std::memcmp(fm, am, fc * sizeof(ut_match)), 0) << q;
        }
        ut_map_close(m);  // frees nothing: the vector owns the memory
    }
    ut_map_close(file_map);
}

TEST(MapFromArcs, InCallerMemoryStatuses) {
    const std::vector<ut_test::TestArc> arcs = city();
    std::vector<std::vector<double>> storage;
    std::vector<ut_arc> u = to_ut_arcs(arcs, &storage);
    size_t need = 0;
    ASSERT_EQ(ut_map_from_arcs_memory_size(u.data(), u.size(), &need), UT_OK);
    std::vector<unsigned char> block(need + 16, 0x3C);
    ut_map *m = nullptr;
    for (size_t bytes : {size_t{0}, size_t{64}, need / 2, need - 1}) {
        m = reinterpret_cast<ut_map *>(&block);
        EXPECT_EQ(ut_map_from_arcs_in(u.data(), u.size(), block.data(), bytes, &m), UT_ERR_MEMORY_TOO_SMALL);
        EXPECT_EQ(m, nullptr);
        for (unsigned char b : block) ASSERT_EQ(b, 0x3C) << "written with " << bytes << " bytes";
    }
    EXPECT_EQ(ut_map_from_arcs_memory_size(u.data(), u.size(), nullptr), UT_ERR_NULL_ARGUMENT);
    EXPECT_EQ(ut_map_from_arcs_memory_size(nullptr, 3, &need), UT_ERR_NULL_ARGUMENT);
    EXPECT_EQ(ut_map_from_arcs_memory_size(u.data(), 0, &need), UT_ERR_MAP_EMPTY);
    EXPECT_EQ(need, 0u);
    EXPECT_EQ(ut_map_from_arcs_in(u.data(), u.size(), nullptr, 1 << 20, &m), UT_ERR_NULL_ARGUMENT);
    EXPECT_EQ(ut_map_from_arcs_in(u.data(), u.size(), block.data(), block.size(), nullptr), UT_ERR_NULL_ARGUMENT);
    // A bad arc: the size query and the build say what ut_map_from_arcs says.
    std::vector<ut_arc> bad = u;
    bad[3].trench.w_left_m = -1.0;
    EXPECT_EQ(ut_map_from_arcs_memory_size(bad.data(), bad.size(), &need), UT_ERR_MAP_CORRUPT);
    EXPECT_EQ(ut_map_from_arcs_in(bad.data(), bad.size(), block.data(), block.size(), &m), UT_ERR_MAP_CORRUPT);
    bad = u;
    bad[4].reserved[1] = 1.0;
    EXPECT_EQ(ut_map_from_arcs_memory_size(bad.data(), bad.size(), &need), UT_ERR_STRUCT_VERSION);
    bad = u;
    bad[5].lon_lat_deg = nullptr;
    EXPECT_EQ(ut_map_from_arcs_in(bad.data(), bad.size(), block.data(), block.size(), &m), UT_ERR_NULL_ARGUMENT);
    // Two arcs with one id: only the build sees it (it sorts); nothing is left behind.
    bad = u;
    bad[7].arc_id = bad[8].arc_id;
    size_t dup_need = 0;
    EXPECT_EQ(ut_map_from_arcs_memory_size(bad.data(), bad.size(), &dup_need), UT_OK);
    EXPECT_EQ(ut_map_from_arcs_in(bad.data(), bad.size(), block.data(), block.size(), &m), UT_ERR_MAP_CORRUPT);
    EXPECT_EQ(m, nullptr);
    EXPECT_EQ(ut_map_from_arcs(bad.data(), bad.size(), &m), UT_ERR_MAP_CORRUPT);
}

}  // namespace
