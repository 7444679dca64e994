// libFuzzer target: the SDK's map reader on whole files (the GeoPackage tables, the layout
// checks, every column, the blobs) and, for a file it accepts, the index and one query.
// Each input is written to a file of this process's own, since the reader takes a path.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "map/map_data.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    static const std::string path = [] {
        const char *tmp = std::getenv("TMPDIR");
        return std::string(tmp != nullptr && *tmp != '\0' ? tmp : "/tmp") + "/ut_fuzz_map_" +
               std::to_string(::getpid()) + ".gpkg";
    }();
    std::FILE *f = std::fopen(path.c_str(), "wb");
    if (f == nullptr) std::abort();
    if (size > 0 && std::fwrite(data, 1, size, f) != size) std::abort();
    std::fclose(f);
    ut::map::MapData map;
    const ut_status s = ut::map::read_map_file(path.c_str(), &map);
    // The same file read by region (the R-tree, or the row-by-row filter without one): a
    // damaged R-tree must not crash it either. A box around the first vertex when the
    // whole read succeeded, else an arbitrary one.
    const bool whole_ok = s == UT_OK && !map.arcs.empty();
    const double lat_deg = whole_ok ? map.lat_rad[0] * 180.0 / M_PI : 60.17;
    const double lon_deg = whole_ok ? map.lon_rad[0] * 180.0 / M_PI : 24.94;
    ut::map::Region region;
    region.whole = false;
    region.min_lat_deg = std::max(lat_deg - 0.01, -90.0);
    region.max_lat_deg = std::min(lat_deg + 0.01, 90.0);
    region.min_lon_deg = std::max(lon_deg - 0.01, -180.0);
    region.max_lon_deg = std::min(lon_deg + 0.01, 180.0);
    ut::map::MapData part;
    const ut_status rs = ut::map::read_map_file(path.c_str(), &part, &region);
    std::remove(path.c_str());
    if (rs == UT_OK) {
        ut::map::build_index(&part);
        ut_match m;
        size_t n = 0;
        (void)ut::map::query_candidates(part, lat_deg, lon_deg, 90.0, 50.0, &m, 1, &n);
    }
    if (s != UT_OK) return 0;
    if (map.arcs.empty()) std::abort();
    ut::map::build_index(&map);
    ut_match matches[4];
    size_t count = 0;
    const ut_status q = ut::map::query_candidates(map, lat_deg, lon_deg, 90.0, 50.0, matches, 4, &count);
    if (q != UT_OK || count == 0) std::abort();  // the query point is a vertex of the map
    return 0;
}
