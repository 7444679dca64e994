// Extraction throughput on Monaco (23k buildings, ~340 km of arcs): reading the OSM file
// into metric footprints, casting every arc with 1 and 2 threads, and the whole extraction
// (read, cast, write the GeoPackage) with 1 and 2 threads from the PBF and from a GeoPackage
// copy of it. Counters give buildings/s and arc-km/s so the thread ratio can be read off
// one run.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <memory>
#include <string>
#include <sys/stat.h>
#include <unistd.h>

#include <gdal_priv.h>
#include <gdal_utils.h>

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

// A folder of this run (removed at exit) with Monaco's lines and multipolygons as a
// GeoPackage (ogr2ogr's conversion): the input whose buildings the extractor reads in
// id ranges on several threads.
struct MonacoGpkg {
    std::string dir, path;
    ~MonacoGpkg() {
        if (!path.empty()) std::remove(path.c_str());
        if (!dir.empty()) ::rmdir(dir.c_str());
    }
};

const MonacoGpkg *monaco_gpkg() {
    static std::unique_ptr<MonacoGpkg> g = []() -> std::unique_ptr<MonacoGpkg> {
        if (!exists(monaco_path())) return nullptr;
        GDALAllRegister();
        char tmpl[] = "/tmp/ut_extract_bench_XXXXXX";
        if (!::mkdtemp(tmpl)) return nullptr;
        auto out = std::make_unique<MonacoGpkg>();
        out->dir = tmpl;
        out->path = out->dir + "/monaco.gpkg";
        GDALDatasetH src = GDALOpenEx(monaco_path().c_str(), GDAL_OF_VECTOR, nullptr, nullptr, nullptr);
        if (!src) return nullptr;
        const char *args[] = {"-f", "GPKG", "lines", "multipolygons", nullptr};
        GDALVectorTranslateOptions *o = GDALVectorTranslateOptionsNew(const_cast<char **>(args), nullptr);
        int failed = 0;
        GDALDatasetH dst = GDALVectorTranslate(out->path.c_str(), nullptr, 1, &src, o, &failed);
        GDALVectorTranslateOptionsFree(o);
        if (dst) GDALClose(dst);
        GDALClose(src);
        if (!dst || failed) return nullptr;
        return out;
    }();
    return g.get();
}

// The whole of utrench-extract's job; range(0) threads, range(1) 0 = from the PBF, 1 = from
// the GeoPackage copy.
void BM_ExtractMonaco(benchmark::State &state) {
    const bool from_gpkg = state.range(1) == 1;
    const MonacoGpkg *g = from_gpkg ? monaco_gpkg() : nullptr;
    if (!exists(monaco_path()) || (from_gpkg && !g)) {
        state.SkipWithError("Monaco extract absent (set UT_DATA_DIR) or not convertible");
        return;
    }
    char tmpl[] = "/tmp/ut_extract_bench_out_XXXXXX";
    if (!::mkdtemp(tmpl)) {
        state.SkipWithError("no temp folder");
        return;
    }
    const std::string out_dir = tmpl;
    ux::ExtractOptions opt;
    if (from_gpkg) {
        opt.layers.roads_path = g->path;
        opt.layers.roads_layer = "lines";
        opt.layers.buildings_path = g->path;
        opt.layers.buildings_layer = "multipolygons";
    } else {
        opt.layers.osm_path = monaco_path();
    }
    opt.output_path = out_dir + "/map.gpkg";
    opt.progress = false;
    opt.cast.threads = static_cast<int>(state.range(0));
    ux::Summary sum;
    for (auto _ : state) {
        sum = ux::run_extraction(opt);
        benchmark::DoNotOptimize(sum.arcs);
    }
    std::remove(opt.output_path.c_str());
    ::rmdir(out_dir.c_str());
    state.counters["arcs_per_s"] =
        benchmark::Counter(static_cast<double>(sum.arcs), benchmark::Counter::kIsIterationInvariantRate);
    state.counters["read_s"] = sum.seconds_read;
    state.counters["cast_s"] = sum.seconds_cast;
    state.counters["write_s"] = sum.seconds_write;
}
BENCHMARK(BM_ExtractMonaco)
    ->ArgNames({"threads", "gpkg"})
    ->Args({1, 0})
    ->Args({2, 0})
    ->Args({1, 1})
    ->Args({2, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
