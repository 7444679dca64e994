// Bare-metal test of the SDK core: solves the noise-free synthetic epoch of tests/solve
// (known position, known trench, extra paths from the independent wall ray trace) on the
// target, and checks
//   - the corrected and LOS-only solutions are the truth to 1 cm, and each satellite's
//     trench state is the ray-traced one (the independent answers of solve_synthetic_test);
//   - every mode solves with the integrity monitor on, in both mixture methods, its error
//     below its UTPL-3D, and the corrected one is still the truth to 1 cm;
//   - nothing allocates: the solver is made by ut_solver_create_in() in a static arena, and
//     malloc, calloc and realloc are wrapped and counted (the program defines no operator
//     new, so libstdc++'s would reach malloc and be counted too) over the creation and
//     every ut_solve();
//   - its stack use (stack painting), which it prints, stays below kStackBudget.
// Runs under qemu-arm as a semihosting program; prints "N passed, M failed" and exits 0
// only when all passed.
#include <cinttypes>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <new>

#include "solve/synthetic.hpp"
#include "test_support.hpp"
#include "urbantrench/ut.h"

namespace {

// The solver's memory; ut_solver_memory_size() says how much of it is needed (printed).
unsigned char g_arena[400 * 1024];
using fw_test::check;

// Stack painting: fill kPaintBytes below the caller's stack pointer with a pattern, run the
// call, find the deepest word that changed.
constexpr std::size_t kPaintBytes = 192 * 1024;
// What a firmware task must give ut_solve: the enumeration mixture is the deepest
// (docs/firmware.md has the figures); a regression beyond this fails.
constexpr std::size_t kStackBudget = 80 * 1024;
constexpr uint32_t kPattern = 0xA5C3E1F7u;

__attribute__((noinline)) uintptr_t stack_pointer() {
    return reinterpret_cast<uintptr_t>(__builtin_frame_address(0));
}
__attribute__((noinline)) uintptr_t paint(uintptr_t top) {
    volatile uint32_t *lo = reinterpret_cast<volatile uint32_t *>((top - 1024 - kPaintBytes) & ~uintptr_t{15});
    volatile uint32_t *hi = reinterpret_cast<volatile uint32_t *>((top - 1024) & ~uintptr_t{15});
    for (volatile uint32_t *p = lo; p < hi; ++p) *p = kPattern;
    return reinterpret_cast<uintptr_t>(lo);
}
std::size_t stack_used(uintptr_t lo, uintptr_t top) {
    const volatile uint32_t *p = reinterpret_cast<const volatile uint32_t *>(lo);
    while (reinterpret_cast<uintptr_t>(p) < top && *p == kPattern) ++p;
    return top - reinterpret_cast<uintptr_t>(p);
}

double error_m(const ut_solution &s, const Eigen::Vector3d &truth) {
    return (Eigen::Vector3d(s.ecef_m[0], s.ecef_m[1], s.ecef_m[2]) - truth).norm();
}

ut_epoch g_epoch;
ut_result g_result;
std::size_t g_max_stack = 0;

// Solves g_epoch with c, counting allocations and measuring the stack of ut_solve().
ut_status solve(const ut_solver_config &c, const char *label) {
    ut_solver *s = nullptr;
    std::size_t need = 0;
    fw_test::allocations = 0, fw_test::bytes = 0, fw_test::counting = true;
    const ut_status ms = ut_solver_memory_size(&c, &need);
    const ut_status cs = ut_solver_create_in(&c, nullptr, g_arena, sizeof g_arena, &s);
    fw_test::counting = false;
    std::printf("%s: ut_solver_create_in: %lu bytes of the arena, %ld allocation(s)\n", label,
                static_cast<unsigned long>(need), fw_test::allocations);
    check(ms == UT_OK && cs == UT_OK && fw_test::allocations == 0, "ut_solver_create_in allocates nothing", static_cast<double>(fw_test::allocations));
    if (cs != UT_OK) return cs;
    fw_test::allocations = 0, fw_test::bytes = 0;
    const uintptr_t top = stack_pointer();
    const uintptr_t lo = paint(top);
    fw_test::counting = true;
    const ut_status st = ut_solve(s, &g_epoch, &g_result);
    fw_test::counting = false;
    const std::size_t used = stack_used(lo, top);
    g_max_stack = used > g_max_stack ? used : g_max_stack;
    std::printf("%s: ut_solve: status %d, stack %lu bytes\n", label, static_cast<int>(st), static_cast<unsigned long>(used));
    check(fw_test::allocations == 0, "ut_solve allocates nothing", static_cast<double>(fw_test::allocations));
    check(used < kStackBudget, "ut_solve stack below the budget", static_cast<double>(used));
    ut_solver_destroy(s);  // frees nothing: the arena is reused by the next solver
    return st;
}

}  // namespace

int main() {
    std::printf("UrbanTrench core on bare metal: sizeof ut_epoch %lu, ut_result %lu, ut_solver_config %lu\n",
                static_cast<unsigned long>(sizeof(ut_epoch)), static_cast<unsigned long>(sizeof(ut_result)),
                static_cast<unsigned long>(sizeof(ut_solver_config)));
    for (double offset : {0.0, 2.5, -3.0}) {
        ut_test::Scene sc;
        sc.lateral_offset_m = offset;
        const std::vector<ut_test::SynthSat> sky = ut_test::robust_sky(sc, 7, 3, 2, 2, true);
        const ut_test::SynthTruth t = ut_test::make_epoch(sc, sky, &g_epoch);
        std::printf("-- lateral offset %.1f m, %lu satellites\n", offset, static_cast<unsigned long>(sky.size()));

        // As tests/solve's CorrectedRecoversPosition: the geometry decision, no monitor.
        ut_solver_config c = ut_solver_config_default();
        c.antenna_height_m = sc.antenna_height_m;
        c.modes = UT_MODE_BIT(UT_MODE_STANDARD) | UT_MODE_BIT(UT_MODE_LOS_ONLY) | UT_MODE_BIT(UT_MODE_CORRECTED);
        c.state_decision = UT_DECISION_GEOMETRY;
        c.integrity_monitoring = 0;
        c.cn0_reference_learned = 0;
        check(solve(c, "corrected") == UT_OK, "ut_solve UT_OK");
        const ut_solution &corr = g_result.solutions[UT_MODE_CORRECTED];
        check(corr.status == UT_OK && error_m(corr, t.ecef) < 0.01, "corrected = truth within 1 cm",
              error_m(corr, t.ecef));
        const ut_solution &los = g_result.solutions[UT_MODE_LOS_ONLY];
        check(los.status == UT_OK && error_m(los, t.ecef) < 0.01, "LOS-only = truth within 1 cm",
              error_m(los, t.ecef));
        int states_ok = 0;
        for (std::size_t i = 0; i < sky.size(); ++i)
            states_ok += static_cast<int>(g_result.sats[i].classification.path) == t.state[i];
        check(states_ok == static_cast<int>(sky.size()), "every trench state is the ray-traced one", states_ok);

        // Every mode, the defaults (integrity monitor on), both mixture methods.
        for (ut_mixture_method method : {UT_MIXTURE_CLOSED_FORM, UT_MIXTURE_ENUMERATION}) {
            ut_solver_config d = ut_solver_config_default();
            d.antenna_height_m = sc.antenna_height_m;
            d.mixture = method;
            d.cn0_reference_learned = 0;  // one epoch: nothing to learn from
            const char *label = method == UT_MIXTURE_CLOSED_FORM ? "all modes, closed form" : "all modes, enumeration";
            solve(d, label);
            for (int m = 0; m < UT_NUM_MODES; ++m) {
                const ut_solution &sol = g_result.solutions[m];
                std::printf("   mode %d: status %d, error %.4f m, HPL %.2f m, UTPL-H %.2f m\n", m,
                            static_cast<int>(sol.status), error_m(sol, t.ecef), sol.hpl_m, sol.utpl_h_m);
            }
            check(g_result.solutions[UT_MODE_STANDARD].status == UT_OK, "standard solves");
            // The trench modes model the reflections and blocked signals; their protection
            // level must bound their error (the standard mode's need not: it takes the
            // blocked satellites' 37 m errors at face value).
            for (int m : {UT_MODE_LOS_ONLY, UT_MODE_CORRECTED, UT_MODE_PROBABILISTIC}) {
                const ut_solution &sol = g_result.solutions[m];
                check(sol.status == UT_OK && error_m(sol, t.ecef) < sol.utpl_3d_m,
                      "trench mode solves and its UTPL-3D bounds its error", error_m(sol, t.ecef));
            }
            const ut_solution &cm = g_result.solutions[UT_MODE_CORRECTED];
            check(cm.status == UT_OK && error_m(cm, t.ecef) < 0.01, "corrected = truth within 1 cm, monitor on",
                  error_m(cm, t.ecef));
        }
    }
    std::printf("deepest ut_solve stack: %lu bytes\n", static_cast<unsigned long>(g_max_stack));
    return fw_test::finish();
}
