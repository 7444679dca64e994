// Link-size probe: the smallest program that creates a solver and solves an epoch, as a
// firmware would link the core (newlib-nano, nosys, --gc-sections). The one allocation,
// in ut_solver_create(), comes from a static arena through the program's own operator new,
// as a firmware without a heap would provide it. Built twice: size_probe calls the SDK,
// size_baseline (UT_SIZE_PROBE_SOLVE undefined) is the same program without the calls;
// the difference is what the core adds. Never run.
#include <cstddef>
#include <new>

#include "urbantrench/ut.h"

namespace {
alignas(16) unsigned char g_arena[512 * 1024];  // the solver: 291,008 bytes on ILP32 today (docs/firmware.md)
std::size_t g_used = 0;
}  // namespace

void *operator new(std::size_t n, const std::nothrow_t &) noexcept {
    n = (n + 15) & ~static_cast<std::size_t>(15);
    if (n > sizeof g_arena - g_used) return nullptr;
    void *p = g_arena + g_used;
    g_used += n;
    return p;
}
void *operator new(std::size_t n, std::align_val_t, const std::nothrow_t &t) noexcept {
    return operator new(n, t);  // the arena is 16-byte aligned; the solver asks for 16
}
void operator delete(void *) noexcept {}
void operator delete(void *, std::size_t) noexcept {}
void operator delete(void *, std::align_val_t) noexcept {}
void operator delete(void *, std::size_t, std::align_val_t) noexcept {}

static ut_epoch g_epoch;
static ut_result g_result;

int main() {
#ifdef UT_SIZE_PROBE_SOLVE
    const ut_solver_config c = ut_solver_config_default();
    ut_solver *s = nullptr;
    if (ut_solver_create(&c, nullptr, &s) != UT_OK) return 1;
    // A real epoch's set-up, so that the solve below is linked and reached as a firmware's is.
    if (ut_epoch_init(&g_epoch, sizeof g_epoch) != UT_OK) return 1;
    const int st = static_cast<int>(ut_solve(s, &g_epoch, &g_result));
    ut_solver_destroy(s);
    return st;
#else
    return static_cast<int>(g_epoch.num_satellites + g_result.num_satellites + g_used);
#endif
}
