// ut_solver_create_in(): a solver in the caller's memory answers as ut_solver_create()'s does,
// bit for bit, over a sequence of epochs that exercises the state carried between them; and
// every bad argument is a status (too small, NULL, a bad config), never a write or a crash.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <vector>

#include "solve/synthetic.hpp"
#include "urbantrench/ut.h"

namespace {

// Memory for a solver at a chosen misalignment from a 64-byte boundary.
struct Arena {
    explicit Arena(size_t bytes, size_t misalign) : storage(bytes + 64 + misalign) {
        const uintptr_t a = reinterpret_cast<uintptr_t>(storage.data());
        base = storage.data() + ((64 - a % 64) % 64) + misalign;
    }
    std::vector<unsigned char> storage;
    unsigned char *base;
};

TEST(SolverCreateIn, SameAnswersBitForBitAsTheHeapSolver) {
    size_t need = 0;
    ASSERT_EQ(ut_solver_memory_size(nullptr, &need), UT_OK);
    EXPECT_GT(need, 100000u);  // the workspace for UT_MAX_SATELLITES satellites
    for (ut_mixture_method method : {UT_MIXTURE_CLOSED_FORM, UT_MIXTURE_ENUMERATION}) {
        for (size_t misalign : {size_t{0}, size_t{1}, size_t{8}, size_t{13}}) {
            ut_solver_config c = ut_solver_config_default();
            c.mixture = method;
            ut_test::Scene sc;
            c.antenna_height_m = sc.antenna_height_m;
            size_t need_c = 0;
            ASSERT_EQ(ut_solver_memory_size(&c, &need_c), UT_OK);
            Arena arena(need_c, misalign);
            std::memset(arena.base, 0xA5, need_c);  // not zeroed: the solver must not rely on it
            ut_solver *heap = nullptr, *placed = nullptr;
            ASSERT_EQ(ut_solver_create(&c, nullptr, &heap), UT_OK);
            ASSERT_EQ(ut_solver_create_in(&c, nullptr, arena.base, need_c, &placed), UT_OK);
            ASSERT_NE(placed, nullptr);
            EXPECT_GE(reinterpret_cast<unsigned char *>(placed), arena.base);
            EXPECT_LT(reinterpret_cast<unsigned char *>(placed), arena.base + 64);
            // A drive of 30 epochs, 0.2 s apart, the receiver moving across the street: the
            // learned C/N0 reference, persistence and prediction carry state between them.
            static ut_epoch e;
            static ut_result r_heap, r_placed;
            for (int k = 0; k < 30; ++k) {
                sc.lateral_offset_m = -3.0 + 0.2 * k;
                const std::vector<ut_test::SynthSat> sky = ut_test::robust_sky(sc, 7, 3, 2, 2, true);
                ut_test::make_epoch(sc, sky, &e);
                e.tow_s += 0.2 * k;
                std::memset(&r_heap, 0, sizeof r_heap);
                std::memset(&r_placed, 0, sizeof r_placed);
                const ut_status s1 = ut_solve(heap, &e, &r_heap);
                const ut_status s2 = ut_solve(placed, &e, &r_placed);
                ASSERT_EQ(s1, s2) << "epoch " << k;
                ASSERT_EQ(s1, UT_OK) << "epoch " << k;
                ASSERT_EQ(std::memcmp(&r_heap, &r_placed, sizeof r_heap), 0)
                    << "epoch " << k << " method " << method << " misalignment " << misalign;
            }
            ut_prediction p1{}, p2{};
            EXPECT_EQ(ut_solver_predict(heap, 2100, 345600.0 + 6.2, &p1), UT_OK);
            EXPECT_EQ(ut_solver_predict(placed, 2100, 345600.0 + 6.2, &p2), UT_OK);
            EXPECT_EQ(std::memcmp(&p1, &p2, sizeof p1), 0);
            ut_solver_destroy(heap);
            ut_solver_destroy(placed);  // frees nothing: the vector still owns the memory
        }
    }
}

TEST(SolverCreateIn, TooSmallIsAStatusAndWritesNothing) {
    size_t need = 0;
    ASSERT_EQ(ut_solver_memory_size(nullptr, &need), UT_OK);
    for (size_t bytes : {size_t{0}, size_t{1}, need / 2, need - 1}) {
        std::vector<unsigned char> memory(need, 0x5A);
        ut_solver *s = reinterpret_cast<ut_solver *>(&memory);  // must be overwritten with NULL
        EXPECT_EQ(ut_solver_create_in(nullptr, nullptr, memory.data(), bytes, &s), UT_ERR_MEMORY_TOO_SMALL)
            << bytes;
        EXPECT_EQ(s, nullptr);
        for (unsigned char b : memory) ASSERT_EQ(b, 0x5A) << "written with " << bytes << " bytes";
    }
    // Exactly the size query's answer is enough, whatever the memory's alignment.
    for (size_t misalign = 0; misalign < 16; ++misalign) {
        Arena arena(need, misalign);
        ut_solver *s = nullptr;
        EXPECT_EQ(ut_solver_create_in(nullptr, nullptr, arena.base, need, &s), UT_OK) << misalign;
        ut_solver_destroy(s);
    }
    EXPECT_STRNE(ut_status_str(UT_ERR_MEMORY_TOO_SMALL), "unknown status");
}

TEST(SolverCreateIn, InvalidArguments) {
    size_t need = 0;
    EXPECT_EQ(ut_solver_memory_size(nullptr, nullptr), UT_ERR_NULL_ARGUMENT);
    ASSERT_EQ(ut_solver_memory_size(nullptr, &need), UT_OK);
    std::vector<unsigned char> memory(need + 64);
    ut_solver *s = nullptr;
    EXPECT_EQ(ut_solver_create_in(nullptr, nullptr, memory.data(), memory.size(), nullptr), UT_ERR_NULL_ARGUMENT);
    EXPECT_EQ(ut_solver_create_in(nullptr, nullptr, nullptr, memory.size(), &s), UT_ERR_NULL_ARGUMENT);
    EXPECT_EQ(s, nullptr);
    ut_solver_config bad = ut_solver_config_default();
    bad.elevation_mask_deg = std::nan("");
    size_t bad_need = 123;
    EXPECT_EQ(ut_solver_memory_size(&bad, &bad_need), UT_ERR_INVALID_CONFIG);
    EXPECT_EQ(bad_need, 0u);
    EXPECT_EQ(ut_solver_create_in(&bad, nullptr, memory.data(), memory.size(), &s), UT_ERR_INVALID_CONFIG);
    // The config is checked before the size: a bad config in too little memory says so.
    EXPECT_EQ(ut_solver_create_in(&bad, nullptr, memory.data(), 1, &s), UT_ERR_INVALID_CONFIG);
    ut_solver_config zero_size = ut_solver_config_default();
    zero_size.struct_size = 0;
    EXPECT_EQ(ut_solver_memory_size(&zero_size, &need), UT_ERR_STRUCT_VERSION);
    EXPECT_EQ(ut_solver_create_in(&zero_size, nullptr, memory.data(), memory.size(), &s), UT_ERR_STRUCT_VERSION);
    EXPECT_EQ(s, nullptr);
}

}  // namespace
