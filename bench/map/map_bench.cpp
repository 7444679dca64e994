// Map matching speed, against a bare in-memory brute-force nearest-segment search over
// the same map (every segment, in one local metric frame, no index).
//
// Arg(n): a map of n random arcs. Arg(0): the map named by the environment variable
// UT_BENCH_MAP (e.g. one written by utrench-extract), skipped when it is unset.
//
// Each benchmark reports a "speedup_vs_brute" counter: brute-force time per query divided
// by the SDK's, both in thread CPU time (the machine is shared), in the same run, on the
// same queries.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdlib>
#include <ctime>
#include <cmath>
#include <memory>
#include <vector>

#include "map/gpkg_test_reader.hpp"
#include "map/map_test_util.hpp"
#include "urbantrench/ut.h"

namespace {

constexpr double kCentreLat = 60.17, kCentreLon = 24.94;
constexpr double kMaxDistanceM = 50.0;

struct Query {
    double lat_deg, lon_deg, heading_deg;
};

// Segments in an equirectangular frame at the map centre: the cheapest possible brute force.
struct BareSegments {
    std::vector<double> ax, ay, dx, dy, inv_len2;
    std::vector<int> arc;
    double centre_lat = 0, centre_lon = 0, m_per_deg_lat = 0, m_per_deg_lon = 0;

    BareSegments(const std::vector<ut_test::TestArc> &arcs, double lat_deg, double lon_deg)
        : centre_lat(lat_deg), centre_lon(lon_deg) {
        m_per_deg_lat = ut_test::meridian_radius_m(centre_lat) * ut_test::kPi / 180;
        m_per_deg_lon = ut_test::normal_radius_m(centre_lat) * std::cos(centre_lat * ut_test::kPi / 180) *
                        ut_test::kPi / 180;
        for (size_t i = 0; i < arcs.size(); ++i)
            for (size_t k = 0; k + 1 < arcs[i].points.size(); ++k) {
                const double x0 = (arcs[i].points[k].lon_deg - centre_lon) * m_per_deg_lon;
                const double y0 = (arcs[i].points[k].lat_deg - centre_lat) * m_per_deg_lat;
                const double x1 = (arcs[i].points[k + 1].lon_deg - centre_lon) * m_per_deg_lon;
                const double y1 = (arcs[i].points[k + 1].lat_deg - centre_lat) * m_per_deg_lat;
                ax.push_back(x0);
                ay.push_back(y0);
                dx.push_back(x1 - x0);
                dy.push_back(y1 - y0);
                const double l2 = (x1 - x0) * (x1 - x0) + (y1 - y0) * (y1 - y0);
                inv_len2.push_back(l2 > 0 ? 1 / l2 : 0);
                arc.push_back(static_cast<int>(i));
            }
    }

    int nearest(const Query &q) const {
        const double qx = (q.lon_deg - centre_lon) * m_per_deg_lon,
                     qy = (q.lat_deg - centre_lat) * m_per_deg_lat;
        double best = kMaxDistanceM * kMaxDistanceM;
        int best_arc = -1;
        for (size_t i = 0; i < ax.size(); ++i) {
            const double wx = qx - ax[i], wy = qy - ay[i];
            const double t = std::clamp((wx * dx[i] + wy * dy[i]) * inv_len2[i], 0.0, 1.0);
            const double ex = wx - t * dx[i], ey = wy - t * dy[i];
            const double d2 = ex * ex + ey * ey;
            if (d2 <= best) {
                best = d2;
                best_arc = arc[i];
            }
        }
        return best_arc;
    }
};

// A map of num_arcs random arcs at a constant density (300 arcs per 3 km x 3 km).
struct Scene {
    ut_test::TempDir dir;
    std::vector<ut_test::TestArc> arcs;
    std::unique_ptr<BareSegments> bare;
    ut_map *map = nullptr;
    std::vector<Query> queries;
    double brute_s_per_query = 0;  // measured once, on first use

    explicit Scene(int num_arcs) {
        std::string path;
        double lat0 = kCentreLat, lon0 = kCentreLon, lat1 = kCentreLat, lon1 = kCentreLon;
        if (num_arcs > 0) {
            const double half_extent_m = 1500.0 * std::sqrt(num_arcs / 300.0);
            arcs = ut_test::random_arcs(num_arcs, 1234, kCentreLat, kCentreLon, half_extent_m);
            path = dir.file("bench.gpkg");
            if (!ut_test::write_test_map(path, arcs).empty()) return;
            lat0 -= ut_test::north_deg(kCentreLat, half_extent_m);
            lat1 += ut_test::north_deg(kCentreLat, half_extent_m);
            lon0 -= ut_test::east_deg(kCentreLat, half_extent_m);
            lon1 += ut_test::east_deg(kCentreLat, half_extent_m);
        } else {
            const char *env = std::getenv("UT_BENCH_MAP");
            if (env == nullptr || *env == '\0') return;
            path = env;
            arcs = ut_test::read_test_map_arcs(path);
        }
        if (arcs.empty() || ut_map_open(path.c_str(), &map) != UT_OK) return;
        if (num_arcs == 0) {
            ut_map_info info;
            ut_map_info_get(map, &info);
            lat0 = info.min_lat_deg, lat1 = info.max_lat_deg, lon0 = info.min_lon_deg,
            lon1 = info.max_lon_deg;
        }
        bare = std::make_unique<BareSegments>(arcs, 0.5 * (lat0 + lat1), 0.5 * (lon0 + lon1));
        std::mt19937_64 rng(5);
        std::uniform_real_distribution<double> lat(lat0, lat1), lon(lon0, lon1), heading(0, 360);
        for (int i = 0; i < 4096; ++i) queries.push_back({lat(rng), lon(rng), heading(rng)});
    }
    ~Scene() { ut_map_close(map); }
};

Scene &scene(int num_arcs) {
    static std::vector<std::pair<int, std::unique_ptr<Scene>>> cache;
    for (auto &entry : cache)
        if (entry.first == num_arcs) return *entry.second;
    cache.emplace_back(num_arcs, std::make_unique<Scene>(num_arcs));
    return *cache.back().second;
}

double thread_cpu_s() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double brute_seconds_per_query(const Scene &s) {
    const size_t n = std::max<size_t>(256, 10000000 / s.bare->ax.size());
    long sink = 0;
    const double t0 = thread_cpu_s();
    for (size_t i = 0; i < n; ++i) sink += s.bare->nearest(s.queries[i % s.queries.size()]);
    const double t1 = thread_cpu_s();
    benchmark::DoNotOptimize(sink);
    return (t1 - t0) / static_cast<double>(n);
}

enum class Kind { kMatch, kMatchHeading, kCandidates16 };

void run(benchmark::State &state, Kind kind) {
    Scene &s = scene(static_cast<int>(state.range(0)));
    if (s.map == nullptr) {
        state.SkipWithError(state.range(0) == 0 ? "UT_BENCH_MAP unset or unreadable"
                                                : "could not write or open the benchmark map");
        return;
    }
    size_t i = 0, found = 0;
    ut_match candidates[16];
    const double t0 = thread_cpu_s();
    for (auto _ : state) {
        const Query &q = s.queries[i++ & (s.queries.size() - 1)];
        ut_match m;
        size_t n = 0;
        ut_status st;
        if (kind == Kind::kCandidates16)
            st = ut_map_candidates(s.map, q.lat_deg, q.lon_deg, q.heading_deg, kMaxDistanceM, candidates, 16,
                                   &n);
        else
            st = ut_map_match(s.map, q.lat_deg, q.lon_deg, kind == Kind::kMatchHeading ? q.heading_deg : NAN,
                              kMaxDistanceM, &m);
        found += st == UT_OK;
        benchmark::DoNotOptimize(m);
    }
    const double sdk_s = (thread_cpu_s() - t0) / static_cast<double>(i);
    state.SetItemsProcessed(static_cast<int64_t>(i));
    state.counters["segments"] = static_cast<double>(s.bare->ax.size());
    state.counters["found_share"] = static_cast<double>(found) / static_cast<double>(i);
    if (s.brute_s_per_query == 0) s.brute_s_per_query = brute_seconds_per_query(s);
    state.counters["speedup_vs_brute"] = s.brute_s_per_query / sdk_s;
}

void BM_BruteForceNearest(benchmark::State &state) {
    Scene &s = scene(static_cast<int>(state.range(0)));
    if (s.map == nullptr) {
        state.SkipWithError(state.range(0) == 0 ? "UT_BENCH_MAP unset or unreadable"
                                                : "could not write or open the benchmark map");
        return;
    }
    size_t i = 0;
    for (auto _ : state) benchmark::DoNotOptimize(s.bare->nearest(s.queries[i++ & (s.queries.size() - 1)]));
    state.SetItemsProcessed(static_cast<int64_t>(i));
}

void BM_Match(benchmark::State &state) {
    run(state, Kind::kMatch);
}
void BM_MatchWithHeading(benchmark::State &state) {
    run(state, Kind::kMatchHeading);
}
void BM_Candidates16(benchmark::State &state) {
    run(state, Kind::kCandidates16);
}

BENCHMARK(BM_BruteForceNearest)->Arg(300)->Arg(5000)->Arg(0);
BENCHMARK(BM_Match)->Arg(300)->Arg(5000)->Arg(0);
BENCHMARK(BM_MatchWithHeading)->Arg(300)->Arg(5000)->Arg(0);
BENCHMARK(BM_Candidates16)->Arg(300)->Arg(5000)->Arg(0);

}  // namespace

BENCHMARK_MAIN();
