// ut_solve allocates nothing: global operator new/delete (and, outside the sanitizers,
// malloc/calloc/realloc) are replaced by counting versions in this test binary.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "solve/synthetic.hpp"
#include "urbantrench/ut.h"

namespace {
std::atomic<long> g_allocations{0};
std::atomic<bool> g_counting{false};
void note() {
    if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

void *operator new(std::size_t n) {
    note();
    if (void *p = std::malloc(n ? n : 1)) return p;
    throw std::bad_alloc();
}
void *operator new[](std::size_t n) {
    note();
    if (void *p = std::malloc(n ? n : 1)) return p;
    throw std::bad_alloc();
}
void *operator new(std::size_t n, const std::nothrow_t &) noexcept {
    note();
    return std::malloc(n ? n : 1);
}
void *operator new[](std::size_t n, const std::nothrow_t &) noexcept {
    note();
    return std::malloc(n ? n : 1);
}
// These deletes pair with the news above, which take their memory from malloc.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void operator delete(void *p) noexcept {
    std::free(p);
}
void operator delete[](void *p) noexcept {
    std::free(p);
}
void operator delete(void *p, std::size_t) noexcept {
    std::free(p);
}
void operator delete[](void *p, std::size_t) noexcept {
    std::free(p);
}

#if defined(__SANITIZE_ADDRESS__)
#define UT_COUNT_MALLOC 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define UT_COUNT_MALLOC 0
#endif
#endif
#ifndef UT_COUNT_MALLOC
#define UT_COUNT_MALLOC 1
#endif

#if UT_COUNT_MALLOC
// glibc's own entry points, so that Eigen's aligned malloc and any C allocation count too.
extern "C" void *__libc_malloc(std::size_t);
extern "C" void *__libc_calloc(std::size_t, std::size_t);
extern "C" void *__libc_realloc(void *, std::size_t);
extern "C" void *malloc(std::size_t n) {
    note();
    return __libc_malloc(n);
}
extern "C" void *calloc(std::size_t a, std::size_t b) {
    note();
    return __libc_calloc(a, b);
}
extern "C" void *realloc(void *p, std::size_t n) {
    note();
    return __libc_realloc(p, n);
}
#endif

namespace {

TEST(Allocation, SolveAllocatesNothingInAnyMode) {
    ut_test::Scene sc;
    sc.lateral_offset_m = 1.5;
    const std::vector<ut_test::SynthSat> sky = ut_test::robust_sky(sc, 7, 3, 2, 2, true);
    static ut_epoch e;
    static ut_result r;
    static ut_gnss_measurement_corrections mc;
    ut_test::make_epoch(sc, sky, &e);
    for (ut_mixture_method method : {UT_MIXTURE_CLOSED_FORM, UT_MIXTURE_ENUMERATION}) {
        for (ut_prob_form form : {UT_PROB_RAMP, UT_PROB_NORMAL_CDF}) {
            ut_solver_config c = ut_solver_config_default();
            c.mixture = method;
            c.prob_form = form;
            c.ramp_width_los_deg = c.ramp_width_reflection_deg = 20.0;  // many hypotheses
            e.street_override.w_left_spread_m = 0.5;
            e.street_override.h_right_spread_m = 2.0;
            ut_solver *s = nullptr;
            ASSERT_EQ(ut_solver_create(&c, nullptr, &s), UT_OK);
            ASSERT_EQ(ut_solve(s, &e, &r), UT_OK);  // warm-up (lazy library initialisation)
            g_allocations = 0;
            g_counting = true;
            const ut_status st = ut_solve(s, &e, &r);
            const ut_status st2 = ut_result_to_measurement_corrections(&r, UT_MODE_PROBABILISTIC, &mc);
            g_counting = false;
            EXPECT_EQ(st, UT_OK);
            EXPECT_EQ(st2, UT_OK);
            EXPECT_EQ(g_allocations.load(), 0) << "method " << method << " form " << form;
            if (method == UT_MIXTURE_ENUMERATION) {
                EXPECT_GT(r.hypotheses_evaluated, 1u);
            }
            ut_solver_destroy(s);
        }
    }
    // The counter itself works.
    g_allocations = 0;
    g_counting = true;
    int *p = new int(3);
    g_counting = false;
    delete p;
    EXPECT_GE(g_allocations.load(), 1);
}

}  // namespace
