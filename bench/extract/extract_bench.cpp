// Extraction throughput on Monaco (23k buildings, ~340 km of arcs): reading the OSM file
// into metric footprints, and casting every arc with 1 and 2 threads. Counters give
// buildings/s and arc-km/s so the thread ratio can be read off one run.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <memory>
#include <string>
#include <sys/stat.h>

#include "urbantrench/extract/extract.hpp"

namespace ux = ut::extract;

namespace {

std::string monaco_path() {
    const char *env = std::getenv("UT_DATA_DIR");
    return std::string(env && *env ? env : UT_DATA_DIR) + "/osm/monaco-2016.osm.pbf";
}

bool exists(const std::string &p) {
    struct stat st;
    return ::stat(p.c_str(), &st) == 0;
}

struct Monaco {
    ux::LayerData data;
    std::vector<ux::Arc> arcs;
    double arc_km = 0.0;
};

const Monaco *monaco() {
    static std::unique_ptr<Monaco> m = []() -> std::unique_ptr<Monaco> {
        if (!exists(monaco_path())) return nullptr;
        auto out = std::make_unique<Monaco>();
        ux::LayerOptions opt;
        opt.osm_path = monaco_path();
        out->data = ux::read_layers(opt);
        out->arcs = ux::split_roads(out->data.roads);
        for (const auto &a : out->arcs) out->arc_km += a.length_m / 1000.0;
        return out;
    }();
    return m.get();
}

void BM_ReadMonaco(benchmark::State &state) {
    if (!exists(monaco_path())) {
        state.SkipWithError("Monaco extract absent (set UT_DATA_DIR)");
        return;
    }
    size_t buildings = 0;
    for (auto _ : state) {
        ux::LayerOptions opt;
        opt.osm_path = monaco_path();
        const ux::LayerData d = ux::read_layers(opt);
        buildings = d.buildings.size();
        benchmark::DoNotOptimize(buildings);
    }
    state.counters["buildings_per_s"] =
        benchmark::Counter(static_cast<double>(buildings), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_ReadMonaco)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_CastMonaco(benchmark::State &state) {
    const Monaco *m = monaco();
    if (!m) {
        state.SkipWithError("Monaco extract absent (set UT_DATA_DIR)");
        return;
    }
    ux::CastOptions opt;
    opt.threads = static_cast<int>(state.range(0));
    for (auto _ : state) {
        const auto profiles = ux::cast_arcs(m->arcs, m->data.buildings, opt);
        benchmark::DoNotOptimize(profiles.data());
    }
    state.counters["buildings_per_s"] = benchmark::Counter(static_cast<double>(m->data.buildings.size()),
                                                           benchmark::Counter::kIsIterationInvariantRate);
    state.counters["arc_km_per_s"] =
        benchmark::Counter(m->arc_km, benchmark::Counter::kIsIterationInvariantRate);
    state.counters["arcs"] = static_cast<double>(m->arcs.size());
}
// Real time: with threads, CPU time of the main thread alone would flatter the result.
BENCHMARK(BM_CastMonaco)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
