// Proves that ut_map_match and ut_map_candidates allocate nothing: this program replaces
// the global operator new (tests/common/counting_allocator.hpp) and counts the calls made
// while queries run.
#include <array>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <new>
#include <vector>

#include <gtest/gtest.h>

#include "common/counting_allocator.hpp"
#include "map/map_blob.hpp"
#include "map/map_test_util.hpp"
#include "urbantrench/ut.h"

namespace {

TEST(MapAllocation, QueriesAllocateNothing) {
    ut_test::TempDir dir;
    const std::string path = dir.file("random.gpkg");
    const auto arcs = ut_test::random_arcs(300, 99, 60.17, 24.94, 1500.0);
    ASSERT_EQ(ut_test::write_test_map(path, arcs), "");
    ut_map *map = nullptr;
    ASSERT_EQ(ut_map_open(path.c_str(), &map), UT_OK);

    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> offset(-1600.0, 1600.0);
    std::vector<std::array<double, 3>> queries;
    for (int i = 0; i < 5000; ++i)
        queries.push_back({60.17 + ut_test::north_deg(60.17, offset(rng)),
                           24.94 + ut_test::east_deg(60.17, offset(rng)),
                           i % 2 ? NAN : (offset(rng) + 1600) / 9});
    ut_match candidates[16];

    // The counter must see allocations at all, or a zero below would prove nothing.
    g_counting = true;
    auto *probe = new std::vector<int>(10);
    g_counting = false;
    delete probe;
    ASSERT_GT(g_allocations.load(), 0);
    g_allocations = 0;

    int ok = 0;
    g_counting = true;
    for (const auto &q : queries) {
        ut_match m;
        size_t n = 0;
        ok += ut_map_match(map, q[0], q[1], q[2], 50.0, &m) == UT_OK;
        ut_map_candidates(map, q[0], q[1], q[2], 200.0, candidates, 16, &n);
        ut_map_candidates(map, q[0], q[1], q[2], 5000.0, candidates, 16, &n);
        ut_map_match(map, q[0], q[1], q[2], -1.0, &m);  // the error paths too
        ut_map_match(map, 95.0, q[1], q[2], 10.0, &m);
    }
    g_counting = false;
    EXPECT_EQ(g_allocations.load(), 0);
    EXPECT_GT(ok, 100);
    ut_map_close(map);
}

// A map in caller memory: its size query, its build and its queries allocate nothing.
TEST(MapAllocation, FromArcsInAllocatesNothing) {
    const auto arcs = ut_test::random_arcs(300, 5, 60.17, 24.94, 1500.0);
    std::vector<std::vector<double>> points(arcs.size());
    std::vector<ut_arc> u(arcs.size());
    for (size_t i = 0; i < arcs.size(); ++i) {
        for (const auto &p : arcs[i].points) points[i].insert(points[i].end(), {p.lon_deg, p.lat_deg});
        ut_arc a{};
        a.arc_id = arcs[i].arc_id;
        a.trench = {arcs[i].w_left_m, arcs[i].w_right_m, arcs[i].h_left_m, arcs[i].h_right_m};
        a.coverage_left = a.coverage_right = 1.0;
        a.lon_lat_deg = points[i].data();
        a.num_vertices = static_cast<uint32_t>(arcs[i].points.size());
        u[i] = a;
    }
    std::vector<unsigned char> memory(4 << 20);
    g_allocations = 0;
    g_counting = true;
    size_t need = 0;
    const ut_status ss = ut_map_from_arcs_memory_size(u.data(), u.size(), &need);
    ut_map *map = nullptr;
    const ut_status bs = ut_map_from_arcs_in(u.data(), u.size(), memory.data(), memory.size(), &map);
    int matched = 0;
    for (int i = 0; i < 2000 && bs == UT_OK; ++i) {
        ut_match m;
        matched += ut_map_match(map, 60.17 + 0.00001 * i, 24.94 - 0.00001 * i, i % 2 ? NAN : 30.0, 80.0, &m) == UT_OK;
    }
    ut_map_close(map);
    g_counting = false;
    EXPECT_EQ(ss, UT_OK);
    ASSERT_EQ(bs, UT_OK);
    EXPECT_LT(need, memory.size());
    EXPECT_GT(matched, 100);
    EXPECT_EQ(g_allocations.load(), 0);
}

// A map from a blob in caller memory: the size query, the build (CRC, checks, index) and the
// queries allocate nothing, and it answers as the heap form of the same blob.
TEST(MapAllocation, FromBlobInAllocatesNothing) {
    const auto arcs = ut_test::random_arcs(300, 8, 60.17, 24.94, 1500.0);
    std::vector<std::vector<double>> storage;
    const std::vector<ut_arc> u = ut_test::to_ut_arcs(arcs, &storage);
    std::vector<ut::map::BlobOpening> openings;
    for (size_t i = 0; i < u.size(); i += 3) {
        ut::map::BlobOpening o;
        o.arc_id = u[i].arc_id;
        o.side = i % 2 ? 1 : -1;
        o.start_m = -5.0;
        o.end_m = 8.0;
        openings.push_back(o);
    }
    std::vector<unsigned char> blob;
    ASSERT_EQ(ut::map::write_blob(u.data(), u.size(), openings.data(), openings.size(), ut::map::BlobMeta{}, &blob),
              UT_OK);
    ut_map *heap_map = nullptr;
    ASSERT_EQ(ut_map_from_blob(blob.data(), blob.size(), &heap_map), UT_OK);
    std::vector<unsigned char> memory(4 << 20);
    std::vector<ut_match> in_answers(2000), heap_answers(2000);
    for (int i = 0; i < 2000; ++i)
        ut_map_match(heap_map, 60.17 + 0.00001 * i, 24.94 - 0.00001 * i, i % 2 ? NAN : 30.0, 80.0, &heap_answers[i]);
    g_allocations = 0;
    g_counting = true;
    size_t need = 0;
    const ut_status ss = ut_map_from_blob_memory_size(blob.data(), blob.size(), &need);
    ut_map *map = nullptr;
    const ut_status bs = ut_map_from_blob_in(blob.data(), blob.size(), memory.data(), memory.size(), &map);
    int matched = 0;
    size_t with_openings = 0;
    for (int i = 0; i < 2000 && bs == UT_OK; ++i) {
        matched += ut_map_match(map, 60.17 + 0.00001 * i, 24.94 - 0.00001 * i, i % 2 ? NAN : 30.0, 80.0,
                                &in_answers[i]) == UT_OK;
        ut_opening o[UT_MAX_OPENINGS_PER_ARC];
        size_t n = 0;
        if (ut_map_openings(map, u[static_cast<size_t>(i) % u.size()].arc_id, o, UT_MAX_OPENINGS_PER_ARC, &n) == UT_OK)
            with_openings += n > 0;
    }
    g_counting = false;
    EXPECT_EQ(ss, UT_OK);
    ASSERT_EQ(bs, UT_OK);
    EXPECT_LT(need, memory.size());
    EXPECT_GT(matched, 100);
    EXPECT_GT(with_openings, 500u);
    EXPECT_EQ(g_allocations.load(), 0);
    EXPECT_EQ(std::memcmp(in_answers.data(), heap_answers.data(), sizeof(ut_match) * in_answers.size()), 0);
    ut_map_close(map);
    ut_map_close(heap_map);
}

}  // namespace
