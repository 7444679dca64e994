// ut_classify throughput against the brute-force ray trace of the tests, in one run.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "common/wall_raytrace.hpp"
#include "urbantrench/ut.h"

namespace {

struct Query {
    ut_trench trench;
    double street_az_deg, offset_m, sat_az_deg, sat_el_deg;
};

const std::vector<Query> &queries() {
    static const std::vector<Query> q = [] {
        std::mt19937_64 rng(1);
        std::uniform_real_distribution<double> u(0.0, 1.0);
        std::vector<Query> v(4096);
        for (Query &x : v) {
            x.trench = {3 + 20 * u(rng), 3 + 20 * u(rng), 40 * u(rng), 40 * u(rng)};
            x.street_az_deg = 360 * u(rng);
            x.offset_m = (u(rng) - 0.5) * 4.0;
            x.sat_az_deg = 360 * u(rng);
            x.sat_el_deg = 90 * u(rng);
        }
        return v;
    }();
    return q;
}

void BM_Classify(benchmark::State &state) {
    const auto &q = queries();
    size_t i = 0;
    ut_classification c;
    for (auto _ : state) {
        const Query &x = q[i++ & 4095];
        benchmark::DoNotOptimize(
            ut_classify(&x.trench, x.street_az_deg, 1.5, x.offset_m, x.sat_az_deg, x.sat_el_deg, &c));
        benchmark::DoNotOptimize(c);
    }
    state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}
BENCHMARK(BM_Classify);

void BM_RayTraceReference(benchmark::State &state) {
    const auto &q = queries();
    size_t i = 0;
    constexpr double kRad = 3.14159265358979323846 / 180.0;
    for (auto _ : state) {
        const Query &x = q[i++ & 4095];
        const ut_test::Walls w{x.trench.w_left_m, x.trench.w_right_m, x.trench.h_left_m, x.trench.h_right_m};
        benchmark::DoNotOptimize(ut_test::trace_state(w, x.street_az_deg * kRad, 1.5, x.offset_m,
                                                      x.sat_az_deg * kRad, x.sat_el_deg * kRad));
    }
    state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}
BENCHMARK(BM_RayTraceReference);

}  // namespace

BENCHMARK_MAIN();
