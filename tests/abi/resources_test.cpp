// Measures what ut.h documents under "Resources", so that the figures cannot go stale:
//  - the stack ut_solve() uses, by painting a thread's stack and running the heaviest
//    configurations (every mode, enumeration, CDF, both state decisions, the monitor with
//    exclusions, a map match) at UT_MAX_SATELLITES satellites of all five constellations;
//  - the heap ut_solver_create() and ut_map_open() keep (live bytes after the call).
// Built without sanitizers (tests/abi/CMakeLists.txt: their redzones would be measured too).
// A plain program: prints the figures, returns non-zero when one is off the header's.
#include <malloc.h>
#include <pthread.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <regex>
#include <string>
#include <vector>

#include "map/gpkg_test_writer.hpp"
#include "solve/synthetic.hpp"
#include "urbantrench/ut.h"

namespace {

constexpr unsigned char kPaint = 0xA5;
constexpr size_t kThreadStack = 4u << 20;

int g_failures = 0;
void check(bool ok, const std::string &what) {
    std::printf("%s %s\n", ok ? "ok  " : "FAIL", what.c_str());
    if (!ok) ++g_failures;
}

// 64 satellites over the scene's street, all five constellations, noise, one faulted range
// so that the monitor excludes and solves again.
void make_big_epoch(const ut_test::Scene &sc, ut_epoch *e) {
    std::vector<ut_test::SynthSat> sky;
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    for (int i = 0; i < UT_MAX_SATELLITES; ++i) {
        const double az = std::fmod(137.5 * i, 360.0), el = 10.0 + 75.0 * uni(rng);
        sky.push_back({static_cast<ut_constellation>(i % UT_NUM_CONSTELLATIONS), i / UT_NUM_CONSTELLATIONS + 1,
                       az, el});
    }
    ut_test::make_epoch(sc, sky, e);
    std::normal_distribution<double> noise(0.0, 2.0);
    for (int i = 0; i < UT_MAX_SATELLITES; ++i) e->sats[i].pseudorange_m += noise(rng);
    e->sats[5].pseudorange_m += 80.0;
}

struct StackJob {
    const ut_solver *solver_for_config;  // unused marker
    ut_solver *solver;
    const ut_epoch *epoch;
    ut_result *result;
    ut_status status;
    size_t used_bytes;
    unsigned char *stack_lo;
};

__attribute__((noinline)) ut_status call_solve(StackJob *j) {
    return ut_solve(j->solver, j->epoch, j->result);
}

void *stack_thread(void *arg) {
    StackJob *j = static_cast<StackJob *>(arg);
    volatile unsigned char here = 0;
    unsigned char *sp = const_cast<unsigned char *>(&here);
    // Paint everything below this frame (the stack grows down), keeping a margin for memset.
    const size_t paint = static_cast<size_t>(sp - j->stack_lo) - 1024;
    std::memset(j->stack_lo, kPaint, paint);
    j->status = call_solve(j);
    size_t k = 0;
    while (k < paint && j->stack_lo[k] == kPaint) ++k;
    j->used_bytes = static_cast<size_t>(sp - (j->stack_lo + k));
    return nullptr;
}

size_t solve_stack_bytes(ut_solver *s, const ut_epoch &e, ut_result *r, ut_status *st) {
    static unsigned char *stack = static_cast<unsigned char *>(std::aligned_alloc(4096, kThreadStack));
    StackJob j{nullptr, s, &e, r, UT_ERR_INTERNAL, 0, stack};
    pthread_attr_t attr;
    pthread_attr_init(&attr);
    pthread_attr_setstack(&attr, stack, kThreadStack);
    pthread_t t;
    if (pthread_create(&t, &attr, stack_thread, &j) != 0) {
        std::printf("FAIL pthread_create\n");
        std::exit(1);
    }
    pthread_join(t, nullptr);
    pthread_attr_destroy(&attr);
    *st = j.status;
    return j.used_bytes;
}

size_t live_heap_bytes() {
    const struct mallinfo2 mi = mallinfo2();
    return mi.uordblks + mi.hblkhd;
}

// A grid city of two-vertex arcs of about 100 m (n_side x n_side blocks) around the scene.
std::vector<ut_test::TestArc> grid_city(const ut_test::Scene &sc, int n_side) {
    std::vector<ut_test::TestArc> arcs;
    const double dlat = 100.0 / 111195.0, dlon = 100.0 / (111195.0 * std::cos(sc.lat_deg * M_PI / 180.0));
    const double lat0 = sc.lat_deg - 0.5 * n_side * dlat, lon0 = sc.lon_deg - 0.5 * n_side * dlon;
    int64_t id = 1;
    for (int i = 0; i <= n_side; ++i)
        for (int k = 0; k < n_side; ++k) {
            ut_test::TestArc ew, ns;
            ew.arc_id = id++;
            ew.points = {{lon0 + k * dlon, lat0 + i * dlat}, {lon0 + (k + 1) * dlon, lat0 + i * dlat}};
            ns.arc_id = id++;
            ns.points = {{lon0 + i * dlon, lat0 + k * dlat}, {lon0 + i * dlon, lat0 + (k + 1) * dlat}};
            arcs.push_back(ew);
            arcs.push_back(ns);
        }
    return arcs;
}

// The number the header gives after `label` (digits, with no separators).
double header_number(const std::string &header, const std::string &pattern) {
    std::smatch m;
    if (!std::regex_search(header, m, std::regex(pattern))) {
        std::printf("FAIL ut.h has no \"%s\"\n", pattern.c_str());
        ++g_failures;
        return NAN;
    }
    return std::stod(m[1].str());
}

}  // namespace

int main(int argc, char **argv) {
    const std::string dir = argc > 1 ? argv[1] : ".";
    const std::string header = ut_test::read_text_file(std::string(UT_SOURCE_DIR) + "/include/urbantrench/ut.h");
    ut_test::Scene sc;
    sc.lateral_offset_m = 1.0;

    // Heap of one solver: whatever the epoch, created once.
    const size_t h0 = live_heap_bytes();
    ut_solver *plain = nullptr;
    if (ut_solver_create(nullptr, nullptr, &plain) != UT_OK) return 1;
    const size_t solver_heap = live_heap_bytes() - h0;
    std::printf("ut_solver_create: %zu bytes of heap (%zu per satellite slot of %d)\n", solver_heap,
                solver_heap / UT_MAX_SATELLITES, UT_MAX_SATELLITES);
    ut_solver_destroy(plain);
    check(std::fabs(static_cast<double>(solver_heap) - UT_SOLVER_HEAP_BYTES) <= 0.1 * UT_SOLVER_HEAP_BYTES,
          "solver heap " + std::to_string(solver_heap) + " within 10 % of UT_SOLVER_HEAP_BYTES " +
              std::to_string(UT_SOLVER_HEAP_BYTES));

    // Heap of a map per arc: two grid cities, the difference over the difference in arcs.
    size_t map_bytes[2] = {0, 0}, map_arcs[2] = {0, 0};
    const int sides[2] = {10, 30};
    std::string big_map;
    for (int k = 0; k < 2; ++k) {
        const std::vector<ut_test::TestArc> arcs = grid_city(sc, sides[k]);
        const std::string path = dir + "/grid" + std::to_string(sides[k]) + ".gpkg";
        const std::string err = ut_test::write_test_map(path, arcs);
        if (!err.empty()) {
            std::printf("FAIL writing %s: %s\n", path.c_str(), err.c_str());
            return 1;
        }
        const size_t before = live_heap_bytes();
        ut_map *map = nullptr;
        if (ut_map_open(path.c_str(), &map) != UT_OK) return 1;
        map_bytes[k] = live_heap_bytes() - before;
        map_arcs[k] = arcs.size();
        ut_map_close(map);
        std::printf("ut_map_open: %zu arcs, %zu bytes of heap (%.0f per arc)\n", map_arcs[k], map_bytes[k],
                    static_cast<double>(map_bytes[k]) / static_cast<double>(map_arcs[k]));
        big_map = path;
    }
    const double per_arc = static_cast<double>(map_bytes[1] - map_bytes[0]) /
                           static_cast<double>(map_arcs[1] - map_arcs[0]);
    std::printf("map heap per additional arc (two-vertex 100 m arcs): %.0f bytes\n", per_arc);
    const double doc_per_arc = header_number(header, "measured ([0-9]+) bytes per arc of two-vertex 100 m arcs");
    check(std::fabs(per_arc - doc_per_arc) <= 0.1 * doc_per_arc,
          "map heap per arc within 10 % of ut.h's " + std::to_string(doc_per_arc));

    // Stack of ut_solve in its heaviest configurations.
    static ut_epoch e_override, e_map;
    static ut_result r;
    make_big_epoch(sc, &e_override);
    e_map = e_override;
    e_map.use_street_override = 0;
    ut_map *map = nullptr;
    if (ut_map_open(big_map.c_str(), &map) != UT_OK) return 1;
    size_t worst = 0;
    std::string worst_case;
    for (int mixture : {UT_MIXTURE_CLOSED_FORM, UT_MIXTURE_ENUMERATION})
        for (int form : {UT_PROB_RAMP, UT_PROB_NORMAL_CDF})
            for (int decision : {UT_DECISION_EVIDENCE, UT_DECISION_GEOMETRY})
                for (int monitored : {1, 0})
                    for (int with_map : {0, 1}) {
                        ut_solver_config c = ut_solver_config_default();
                        c.mixture = mixture;
                        c.prob_form = form;
                        c.state_decision = decision;
                        c.integrity_monitoring = monitored;
                        c.max_exclusions = 8;
                        c.ramp_width_los_deg = c.ramp_width_reflection_deg = 20.0;  // many hypotheses
                        c.prune_weight = 0.0;
                        c.match_radius_m = 200.0;
                        ut_solver *s = nullptr;
                        if (ut_solver_create(&c, with_map ? map : nullptr, &s) != UT_OK) return 1;
                        ut_status st = UT_ERR_INTERNAL;
                        size_t used = 0;
                        for (int rep = 0; rep < 2; ++rep)  // the second epoch has evidence carried over
                            used = std::max(used, solve_stack_bytes(s, with_map ? e_map : e_override, &r, &st));
                        ut_solver_destroy(s);
                        char name[160];
                        std::snprintf(name, sizeof name,
                                      "mixture %d form %d decision %d monitor %d map %d: status %d, %zu bytes",
                                      mixture, form, decision, monitored, with_map, st, used);
                        std::printf("ut_solve stack, %s\n", name);
                        if (st != UT_OK && st != UT_ERR_INTEGRITY_FAILED && st != UT_ERR_INTEGRITY_UNAVAILABLE) {
                            check(false, std::string("solved: ") + name);
                        }
                        if (used > worst) worst = used, worst_case = name;
                    }
    ut_map_close(map);
    std::printf("ut_solve worst-case stack: %zu bytes (%s)\n", worst, worst_case.c_str());
    // The bound holds in every build; that it is not stale (at least half used) is checked in
    // the build it was measured in (ut.h: RelWithDebInfo): -O3 frames are a third smaller.
#ifdef UT_STACK_FIGURE_BUILD
    check(worst <= UT_SOLVE_STACK_BYTES_MAX && worst * 2 >= UT_SOLVE_STACK_BYTES_MAX,
          "ut_solve stack " + std::to_string(worst) + " within 50-100 % of UT_SOLVE_STACK_BYTES_MAX " +
              std::to_string(UT_SOLVE_STACK_BYTES_MAX));
#else
    check(worst <= UT_SOLVE_STACK_BYTES_MAX,
          "ut_solve stack " + std::to_string(worst) + " within UT_SOLVE_STACK_BYTES_MAX " +
              std::to_string(UT_SOLVE_STACK_BYTES_MAX));
#endif
    return g_failures == 0 ? 0 : 1;
}
