// Link-size probe: the smallest program that builds a map from arcs, creates a solver with it
// and solves an epoch, as a firmware would link the core (newlib-nano, nosys, --gc-sections).
// The map and the solver live in static arenas (ut_map_from_arcs_in, ut_solver_create_in):
// no heap, no operator new of the program's. Built
// twice: size_probe calls the SDK, size_baseline (UT_SIZE_PROBE_SOLVE undefined) is the same
// program without the calls; the difference is what the core adds. Never run.
#include <cstddef>

#include "urbantrench/ut.h"

namespace {
unsigned char g_arena[400 * 1024];  // ut_solver_memory_size(): 347,615 bytes on ILP32 (docs/firmware.md)
unsigned char g_map_arena[4 * 1024];
const double g_street[] = {24.9384, 60.1699, 24.9402, 60.1702};
}  // namespace

static ut_epoch g_epoch;
static ut_result g_result;

int main() {
#ifdef UT_SIZE_PROBE_SOLVE
    ut_arc a = {};
    a.arc_id = 1;
    a.trench = {9.0, 9.0, 20.0, 20.0};
    a.lon_lat_deg = g_street;
    a.num_vertices = 2;
    ut_map *map = nullptr;
    if (ut_map_from_arcs_in(&a, 1, g_map_arena, sizeof g_map_arena, &map) != UT_OK) return 1;
    const ut_solver_config c = ut_solver_config_default();
    ut_solver *s = nullptr;
    if (ut_solver_create_in(&c, map, g_arena, sizeof g_arena, &s) != UT_OK) return 1;
    // A real epoch's set-up, so that the solve below is linked and reached as a firmware's is.
    if (ut_epoch_init(&g_epoch, sizeof g_epoch) != UT_OK) return 1;
    const int st = static_cast<int>(ut_solve(s, &g_epoch, &g_result));
    ut_solver_destroy(s);
    ut_map_close(map);
    return st;
#else
    return static_cast<int>(g_epoch.num_satellites + g_result.num_satellites + g_arena[0] + g_map_arena[0] + g_street[0]);
#endif
}
