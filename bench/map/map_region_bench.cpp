// A map of a million arcs or more, opened whole and by region: open time, peak and kept
// heap, bytes per arc, matching speed and a recentre.
//
// The map is a city replicated on a square lattice of copies (each shifted by the city's
// extent plus 50 m, arc ids renumbered), written with the tests' GeoPackage writer and the
// standard R-tree rtree_ut_arcs_geom. The city: --city FILE (any trench map, e.g. the one
// utrench-extract makes of ../shared/data/osm/helsinki-center-2019.osm.pbf), else 1,000
// random arcs over 2 x 2 km. The file is written once and reused (same --map, same count).
//
// Every measurement runs in a child process of its own (fork), so that one's heap and
// peak do not carry into the next. Heap: this program replaces malloc and friends with
// counting wrappers over glibc's (live bytes by malloc_usable_size, and their peak), which
// SQLite's allocations go through too. Times: wall clock (CLOCK_MONOTONIC) and the
// process's CPU time; the machine is shared, so CPU time is the figure to compare.
//
//   ut_map_region_bench [--city FILE.gpkg] [--copies 1024] [--map FILE.gpkg]
//                       [--box-m 2000] [--queries 200000]
#include <malloc.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "map/gpkg_test_reader.hpp"
#include "map/map_test_util.hpp"
#include "urbantrench/ut.h"

// ---- counting allocator (glibc; not under a sanitizer, which has its own malloc) ----
#if defined(__SANITIZE_ADDRESS__)
#define UT_COUNT_HEAP 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define UT_COUNT_HEAP 0
#endif
#endif
#ifndef UT_COUNT_HEAP
#define UT_COUNT_HEAP 1
#endif

namespace {
std::atomic<long long> g_live{0}, g_peak{0};
}  // namespace

#if UT_COUNT_HEAP
extern "C" {
void *__libc_malloc(size_t);
void __libc_free(void *);
void *__libc_calloc(size_t, size_t);
void *__libc_realloc(void *, size_t);
void *__libc_memalign(size_t, size_t);
}

namespace {
inline void count_in(void *p) {
    if (p == nullptr) return;
    const long long now = g_live += static_cast<long long>(malloc_usable_size(p));
    long long peak = g_peak.load(std::memory_order_relaxed);
    while (now > peak && !g_peak.compare_exchange_weak(peak, now)) {
    }
}
inline void count_out(void *p) {
    if (p != nullptr) g_live -= static_cast<long long>(malloc_usable_size(p));
}
}  // namespace

extern "C" {
__attribute__((visibility("default"))) void *malloc(size_t n) {
    void *p = __libc_malloc(n);
    count_in(p);
    return p;
}
__attribute__((visibility("default"))) void free(void *p) {
    count_out(p);
    __libc_free(p);
}
__attribute__((visibility("default"))) void *calloc(size_t a, size_t b) {
    void *p = __libc_calloc(a, b);
    count_in(p);
    return p;
}
__attribute__((visibility("default"))) void *realloc(void *old, size_t n) {
    count_out(old);
    void *p = __libc_realloc(old, n);
    // On failure the old block stays allocated.
    count_in(p != nullptr ? p : (n > 0 ? old : nullptr));
    return p;
}
__attribute__((visibility("default"))) void *memalign(size_t a, size_t n) {
    void *p = __libc_memalign(a, n);
    count_in(p);
    return p;
}
__attribute__((visibility("default"))) void *aligned_alloc(size_t a, size_t n) {
    return memalign(a, n);
}
__attribute__((visibility("default"))) int posix_memalign(void **out, size_t a, size_t n) {
    void *p = memalign(a, n);
    if (p == nullptr) return ENOMEM;
    *out = p;
    return 0;
}
}
#endif

namespace {

using ut_test::TestArc;

template <class T>
double mib(T bytes) {
    return static_cast<double>(bytes) / 1048576.0;
}

double wall_s() {
    timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}
double cpu_s() {
    timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

struct Options {
    std::string city, map = "/tmp/ut_region_bench.gpkg";
    int copies = 1024;
    double box_m = 2000;
    int queries = 200000;
};

struct Extent {
    double min_lat = 1e300, min_lon = 1e300, max_lat = -1e300, max_lon = -1e300;
};

Extent extent_of(const std::vector<TestArc> &arcs) {
    Extent e;
    for (const TestArc &a : arcs)
        for (const auto &p : a.points) {
            e.min_lat = std::min(e.min_lat, p.lat_deg);
            e.max_lat = std::max(e.max_lat, p.lat_deg);
            e.min_lon = std::min(e.min_lon, p.lon_deg);
            e.max_lon = std::max(e.max_lon, p.lon_deg);
        }
    return e;
}

// The city and the lattice of copies; side x side copies, the first `copies` of them.
struct Country {
    std::vector<TestArc> city;
    Extent city_extent;
    int side = 0;
    double step_lat = 0, step_lon = 0;  // degrees between copies
    Extent extent;                      // of the whole map
};

Country plan(const Options &o) {
    Country c;
    c.city = o.city.empty() ? ut_test::random_arcs(1000, 7, 60.17, 24.94, 1000.0) : ut_test::read_test_map_arcs(o.city);
    if (c.city.empty()) {
        std::fprintf(stderr, "no arcs in the city\n");
        std::exit(2);
    }
    c.city_extent = extent_of(c.city);
    const double lat0 = c.city_extent.min_lat;
    c.step_lat = c.city_extent.max_lat - c.city_extent.min_lat + ut_test::north_deg(lat0, 50.0);
    c.step_lon = c.city_extent.max_lon - c.city_extent.min_lon + ut_test::east_deg(lat0, 50.0);
    c.side = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(o.copies))));
    c.extent = c.city_extent;
    c.extent.max_lat += (c.side - 1) * c.step_lat;
    c.extent.max_lon += (c.side - 1) * c.step_lon;
    return c;
}

void write_country(const Options &o, const Country &c) {
    std::vector<TestArc> arcs;
    arcs.reserve(c.city.size() * static_cast<size_t>(o.copies));
    int64_t id = 1;
    for (int k = 0; k < o.copies; ++k) {
        const double dlat = (k / c.side) * c.step_lat, dlon = (k % c.side) * c.step_lon;
        for (const TestArc &a : c.city) {
            TestArc b = a;
            b.blob.clear();
            b.arc_id = id++;
            for (auto &p : b.points) {
                p.lat_deg += dlat;
                p.lon_deg += dlon;
            }
            arcs.push_back(std::move(b));
        }
    }
    ut_test::MapOptions mo;
    mo.rtree = true;
    const std::string err = ut_test::write_test_map(o.map, arcs, mo);
    if (!err.empty()) {
        std::fprintf(stderr, "writing %s: %s\n", o.map.c_str(), err.c_str());
        std::exit(2);
    }
}

// Arcs in an existing map (its R-tree's rows), -1 when there is none.
int64_t arcs_in_file(const std::string &path) {
    sqlite3 *db = nullptr;
    int64_t n = -1;
    if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK) {
        sqlite3_stmt *st = nullptr;
        if (sqlite3_prepare_v2(db, "SELECT count(*) FROM rtree_ut_arcs_geom", -1, &st, nullptr) == SQLITE_OK &&
            sqlite3_step(st) == SQLITE_ROW)
            n = sqlite3_column_int64(st, 0);
        sqlite3_finalize(st);
    }
    sqlite3_close(db);
    return n;
}

struct Result {
    int status = -1;
    int64_t arcs = 0;
    double open_wall_s = 0, open_cpu_s = 0;
    long long peak_bytes = 0, kept_bytes = 0;
    uint64_t memory_bytes = 0;
    double match_us = 0, matched_share = 0;
    int recentre_status = -1;
    double recentre_cpu_s = 0;
    long long recentre_peak_bytes = 0;
    int64_t recentre_arcs = 0;
};

// Runs f in a child process and returns what it wrote.
template <class F>
Result in_child(F f) {
    int fds[2];
    if (pipe(fds) != 0) std::exit(2);
    const pid_t pid = fork();
    if (pid == 0) {
        close(fds[0]);
        const Result r = f();
        if (write(fds[1], &r, sizeof r) != static_cast<ssize_t>(sizeof r)) _exit(3);
        _exit(0);
    }
    close(fds[1]);
    Result r;
    const ssize_t n = read(fds[0], &r, sizeof r);
    close(fds[0]);
    int status = 0;
    waitpid(pid, &status, 0);
    if (n != static_cast<ssize_t>(sizeof r)) std::fprintf(stderr, "a measurement's child failed\n");
    return r;
}

struct Query {
    double lat, lon, heading;
};

Result measure(const Options &o, const Country &c, const Extent *box, const std::vector<Query> &queries,
               const Query *recentre_to) {
    Result r;
    const long long base = g_live.load();
    g_peak = base;
    const double w0 = wall_s(), c0 = cpu_s();
    ut_map *map = nullptr;
    r.status = box ? ut_map_open_region(o.map.c_str(), box->min_lat, box->min_lon, box->max_lat, box->max_lon, &map)
                   : ut_map_open(o.map.c_str(), &map);
    r.open_cpu_s = cpu_s() - c0;
    r.open_wall_s = wall_s() - w0;
    r.peak_bytes = g_peak.load() - base;
    r.kept_bytes = g_live.load() - base;
    if (r.status != UT_OK) return r;
    ut_map_info info;
    ut_map_info_get(map, &info);
    r.arcs = info.num_arcs;
    ut_map_region rg;
    ut_map_region_get(map, &rg);
    r.memory_bytes = rg.memory_bytes;
    // Matching: the same queries on either map (all well inside the region's box).
    int matched = 0;
    const double q0 = cpu_s();
    for (const Query &q : queries) {
        ut_match m;
        matched += ut_map_match(map, q.lat, q.lon, q.heading, 30.0, &m) == UT_OK;
    }
    r.match_us = 1e6 * (cpu_s() - q0) / static_cast<double>(queries.size());
    r.matched_share = static_cast<double>(matched) / static_cast<double>(queries.size());
    if (recentre_to != nullptr) {
        const long long before = g_live.load();
        g_peak = before;
        const double r0 = cpu_s();
        r.recentre_status = ut_map_recentre(map, recentre_to->lat, recentre_to->lon);
        r.recentre_cpu_s = cpu_s() - r0;
        r.recentre_peak_bytes = g_peak.load() - before;
        ut_map_info_get(map, &info);
        r.recentre_arcs = info.num_arcs;
    }
    (void)c;
    ut_map_close(map);
    return r;
}

void print(const char *name, const Result &r) {
    if (r.status != UT_OK) {
        std::printf("%-22s status %d (%s)\n", name, r.status, ut_status_str(r.status));
        return;
    }
    std::printf("%-22s %9lld arcs  open %7.3f s CPU (%7.3f s wall, %6.2f ms per 1,000 arcs)  peak heap %8.1f MiB  "
                "kept %8.1f MiB (ut_map_region_get %8.1f MiB, %4.0f bytes per arc)  match %6.2f us (%2.0f %% matched)\n",
                name, static_cast<long long>(r.arcs), r.open_cpu_s, r.open_wall_s,
                1e3 * r.open_cpu_s / (static_cast<double>(r.arcs) / 1000.0), mib(r.peak_bytes),
                mib(r.kept_bytes), mib(r.memory_bytes),
                static_cast<double>(r.kept_bytes) / static_cast<double>(r.arcs), r.match_us, 100.0 * r.matched_share);
    if (r.recentre_status >= 0)
        std::printf("%-22s ut_map_recentre 0.75 box north: status %d, %.3f s CPU, peak %.1f MiB above the map, %lld arcs\n",
                    "", r.recentre_status, r.recentre_cpu_s, mib(r.recentre_peak_bytes),
                    static_cast<long long>(r.recentre_arcs));
}

}  // namespace

int main(int argc, char **argv) {
    Options o;
    for (int i = 1; i + 1 < argc; i += 2) {
        const std::string k = argv[i], v = argv[i + 1];
        if (k == "--city") o.city = v;
        else if (k == "--copies") o.copies = std::max(1, std::atoi(v.c_str()));
        else if (k == "--map") o.map = v;
        else if (k == "--box-m") o.box_m = std::atof(v.c_str());
        else if (k == "--queries") o.queries = std::max(1, std::atoi(v.c_str()));
        else {
            std::fprintf(stderr, "unknown option %s\n", k.c_str());
            return 2;
        }
    }
    const Country c = plan(o);
    const int64_t want = static_cast<int64_t>(c.city.size()) * o.copies;
    if (arcs_in_file(o.map) != want) {
        std::printf("writing %s: %lld arcs (%d copies of %zu, %d x %d lattice)...\n", o.map.c_str(),
                    static_cast<long long>(want), o.copies, c.city.size(), c.side, c.side);
        std::fflush(stdout);
        const double w0 = wall_s();
        in_child([&] {
            write_country(o, c);
            return Result{};
        });
        std::printf("written in %.1f s\n", wall_s() - w0);
    }
    std::printf("map %s: %lld arcs over %.1f x %.1f km (copies of a city of %zu arcs, %.2f x %.2f km)\n", o.map.c_str(),
                static_cast<long long>(want),
                (c.extent.max_lat - c.extent.min_lat) / ut_test::north_deg(c.extent.min_lat, 1000.0),
                (c.extent.max_lon - c.extent.min_lon) / ut_test::east_deg(c.extent.min_lat, 1000.0), c.city.size(),
                (c.city_extent.max_lat - c.city_extent.min_lat) / ut_test::north_deg(c.city_extent.min_lat, 1000.0),
                (c.city_extent.max_lon - c.city_extent.min_lon) / ut_test::east_deg(c.city_extent.min_lat, 1000.0));

    // The region: a box of box_m around the middle of the map; queries within its central
    // part (box_m / 2 wide), where a 30 m search stays inside it.
    const double lat = 0.5 * (c.extent.min_lat + c.extent.max_lat), lon = 0.5 * (c.extent.min_lon + c.extent.max_lon);
    auto box_of = [&](double half_m) {
        return Extent{lat - ut_test::north_deg(lat, half_m), lon - ut_test::east_deg(lat, half_m),
                      lat + ut_test::north_deg(lat, half_m), lon + ut_test::east_deg(lat, half_m)};
    };
    std::vector<Query> queries;
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> off(-0.25 * o.box_m, 0.25 * o.box_m), unit(0, 1);
    for (int i = 0; i < o.queries; ++i)
        queries.push_back({lat + ut_test::north_deg(lat, off(rng)), lon + ut_test::east_deg(lat, off(rng)),
                           unit(rng) < 0.5 ? std::nan("") : 360 * unit(rng)});
    const Extent small = box_of(0.5 * o.box_m), large = box_of(2.5 * o.box_m);
    const Query recentre_to = {lat + ut_test::north_deg(lat, 0.75 * o.box_m), lon, 0};
    std::printf("region: %.0f m box around %.5f, %.5f; %d match queries (30 m, half with a heading) within its "
                "central %.0f m\n\n", o.box_m, lat, lon, o.queries, 0.5 * o.box_m);

    // Warm the file into the page cache first, so that every open reads it from memory alike.
    in_child([&] { return measure(o, c, &small, {queries[0]}, nullptr); });
    const Result region = in_child([&] { return measure(o, c, &small, queries, &recentre_to); });
    print("region (box)", region);
    const Result wide = in_child([&] { return measure(o, c, &large, queries, nullptr); });
    print("region (5 x box)", wide);
    const Result whole = in_child([&] { return measure(o, c, nullptr, queries, nullptr); });
    print("whole map", whole);
    if (whole.status == UT_OK && region.status == UT_OK)
        std::printf("\nwhole / region: open CPU %.0fx, peak heap %.0fx, kept heap %.0fx; match time ratio %.2f\n",
                    whole.open_cpu_s / region.open_cpu_s, static_cast<double>(whole.peak_bytes) / static_cast<double>(region.peak_bytes),
                    static_cast<double>(whole.kept_bytes) / static_cast<double>(region.kept_bytes), whole.match_us / region.match_us);
    rusage ru;
    getrusage(RUSAGE_CHILDREN, &ru);
    std::printf("largest child's max RSS: %.1f MiB\n", static_cast<double>(ru.ru_maxrss) / 1024.0);
    return whole.status == UT_OK && region.status == UT_OK ? 0 : 1;
}
