// Link-size probe: the smallest program that creates a solver and solves an epoch, as a
// firmware would link the core (newlib-nano, nosys, --gc-sections). The solver lives in a
// static arena (ut_solver_create_in): no heap, no operator new of the program's. Built
// twice: size_probe calls the SDK, size_baseline (UT_SIZE_PROBE_SOLVE undefined) is the same
// program without the calls; the difference is what the core adds. Never run.
#include <cstddef>

#include "urbantrench/ut.h"

namespace {
unsigned char g_arena[400 * 1024];  // ut_solver_memory_size(): 347,6xx bytes on ILP32 (docs/firmware.md)
}  // namespace

static ut_epoch g_epoch;
static ut_result g_result;

int main() {
#ifdef UT_SIZE_PROBE_SOLVE
    const ut_solver_config c = ut_solver_config_default();
    ut_solver *s = nullptr;
    if (ut_solver_create_in(&c, nullptr, g_arena, sizeof g_arena, &s) != UT_OK) return 1;
    // A real epoch's set-up, so that the solve below is linked and reached as a firmware's is.
    if (ut_epoch_init(&g_epoch, sizeof g_epoch) != UT_OK) return 1;
    const int st = static_cast<int>(ut_solve(s, &g_epoch, &g_result));
    ut_solver_destroy(s);
    return st;
#else
    return static_cast<int>(g_epoch.num_satellites + g_result.num_satellites + g_arena[0]);
#endif
}
