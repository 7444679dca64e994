// Proves that ut_map_match and ut_map_candidates allocate nothing: this program replaces
// the global operator new (tests/common/counting_allocator.hpp) and counts the calls made
// while queries run.
#include <array>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>

#include <gtest/gtest.h>

#include "common/counting_allocator.hpp"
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

}  // namespace
