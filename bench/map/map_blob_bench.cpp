// Loading a map: ut_map_from_blob / ut_map_from_blob_in of a UTB blob against ut_map_open of
// the GeoPackage it was made from (docs/firmware.md, "The map as a blob").
//
// Arg(n): a map of n random arcs (written by the tests' GeoPackage writer, the blob made of it
// by the SDK's writer). Arg(0): the GeoPackage named by UT_BENCH_MAP (e.g. utrench-extract's
// Berlin map), skipped when unset.
//
// Counters: blob_bytes_per_arc, arena_bytes (ut_map_from_blob_memory_size), and on the blob
// benchmarks speedup_vs_gpkg: ut_map_open's thread CPU time per open, measured in the same run
// just before, divided by this benchmark's (the machine is shared: ratios, not seconds).
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <ctime>
#include <string>
#include <vector>

#include "map/map_blob.hpp"
#include "map/map_test_util.hpp"
#include "urbantrench/ut.h"

namespace {

struct Maps {
    std::string path;
    std::vector<unsigned char> blob;
    int64_t arcs = 0;
    size_t arena_bytes = 0;
};

// One map per argument for the whole run.
const Maps *maps_for(int64_t n, ut_test::TempDir *dir) {
    static Maps cache[2];
    Maps &m = cache[n == 0 ? 0 : 1];
    if (!m.path.empty() && (n == 0 || m.arcs == n)) return &m;
    if (n == 0) {
        const char *env = std::getenv("UT_BENCH_MAP");
        if (env == nullptr) return nullptr;
        m.path = env;
    } else {
        m.path = dir->file("bench_" + std::to_string(n) + ".gpkg");
        if (!ut_test::write_test_map(m.path, ut_test::random_arcs(static_cast<int>(n), 5, 60.17, 24.94, 2000.0)).empty())
            return nullptr;
    }
    if (ut::map::blob_from_geopackage(m.path.c_str(), nullptr, &m.blob) != UT_OK) return nullptr;
    ut_map *map = nullptr;
    if (ut_map_from_blob(m.blob.data(), m.blob.size(), &map) != UT_OK) return nullptr;
    ut_map_info info;
    ut_map_info_get(map, &info);
    m.arcs = info.num_arcs;
    ut_map_close(map);
    ut_map_from_blob_memory_size(m.blob.data(), m.blob.size(), &m.arena_bytes);
    return &m;
}

double thread_cpu_s() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// ut_map_open's CPU time per open, over at least 0.2 s.
double gpkg_open_s(const Maps &m) {
    int runs = 0;
    const double t0 = thread_cpu_s();
    do {
        ut_map *map = nullptr;
        ut_map_open(m.path.c_str(), &map);
        ut_map_close(map);
        ++runs;
    } while (thread_cpu_s() - t0 < 0.2);
    return (thread_cpu_s() - t0) / runs;
}

void counters(benchmark::State &state, const Maps &m) {
    state.counters["arcs"] = static_cast<double>(m.arcs);
    state.counters["blob_bytes_per_arc"] = static_cast<double>(m.blob.size()) / static_cast<double>(m.arcs);
    state.counters["arena_bytes"] = static_cast<double>(m.arena_bytes);
}

ut_test::TempDir &bench_dir() {
    static ut_test::TempDir dir;
    return dir;
}

void BM_OpenGeoPackage(benchmark::State &state) {
    const Maps *m = maps_for(state.range(0), &bench_dir());
    if (m == nullptr) return state.SkipWithError("no map (set UT_BENCH_MAP for Arg(0))");
    for (auto _ : state) {
        ut_map *map = nullptr;
        benchmark::DoNotOptimize(ut_map_open(m->path.c_str(), &map));
        ut_map_close(map);
    }
    counters(state, *m);
}

template <bool kInCallerMemory>
void BM_FromBlob(benchmark::State &state) {
    const Maps *m = maps_for(state.range(0), &bench_dir());
    if (m == nullptr) return state.SkipWithError("no map (set UT_BENCH_MAP for Arg(0))");
    const double gpkg_s = gpkg_open_s(*m);
    std::vector<unsigned char> memory(kInCallerMemory ? m->arena_bytes : 0);
    int64_t runs = 0;
    const double t0 = thread_cpu_s();
    for (auto _ : state) {
        ut_map *map = nullptr;
        if (kInCallerMemory)
            benchmark::DoNotOptimize(ut_map_from_blob_in(m->blob.data(), m->blob.size(), memory.data(), memory.size(), &map));
        else
            benchmark::DoNotOptimize(ut_map_from_blob(m->blob.data(), m->blob.size(), &map));
        ut_map_close(map);
        ++runs;
    }
    const double blob_s = (thread_cpu_s() - t0) / static_cast<double>(runs);
    counters(state, *m);
    state.counters["speedup_vs_gpkg"] = gpkg_s / blob_s;
}

BENCHMARK(BM_OpenGeoPackage)->Arg(1000)->Arg(0)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_FromBlob, false)->Arg(1000)->Arg(0)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_FromBlob, true)->Arg(1000)->Arg(0)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
