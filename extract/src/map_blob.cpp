// The UTB blob of a trench map (docs/map-blob.md), for utrench-extract --blob and
// utrench-map-blob: the GeoPackage read back by the SDK's own reader (so the blob holds what
// ut_map_open would load, checked as it checks), written atomically beside the map.
#include <string>
#include <vector>

#include "gpkg_writer.hpp"
#include "map/map_blob.hpp"
#include "urbantrench/extract/extract.hpp"
#include "urbantrench/ut.h"
#include "urbantrench_tools/safe_output.hpp"

namespace ut {
namespace extract {

namespace {

// 64 hex digits as 32 bytes.
std::vector<unsigned char> hex_bytes(const std::string &hex) {
    std::vector<unsigned char> out;
    auto digit = [](char c) { return c <= '9' ? c - '0' : c - 'a' + 10; };
    for (size_t i = 0; i + 1 < hex.size(); i += 2)
        out.push_back(static_cast<unsigned char>(digit(hex[i]) * 16 + digit(hex[i + 1])));
    return out;
}

}  // namespace

BlobSummary write_map_blob(const std::string &map_path, const std::string &blob_path) {
    ut::io::AtomicFile out;
    const BlobSummary sum = stage_map_blob(map_path, blob_path, out);
    if (const std::string err = out.commit(); !err.empty()) throw Error(err);
    return sum;
}

BlobSummary stage_map_blob(const std::string &map_path, const std::string &blob_path,
                           ut::io::AtomicFile &out) {
    const std::vector<unsigned char> sha = hex_bytes(sha256_file(map_path));
    std::vector<unsigned char> blob;
    const ut_status s = ut::map::blob_from_geopackage(map_path.c_str(), sha.data(), &blob);
    if (s != UT_OK) throw Error("cannot make a blob of '" + map_path + "': " + ut_status_str(s));
    BlobSummary sum;
    sum.bytes = blob.size();
    ut_map *map = nullptr;
    if (ut_map_from_blob(blob.data(), blob.size(), &map) == UT_OK) {
        ut_map_info info;
        ut_map_info_get(map, &info);
        sum.arcs = static_cast<size_t>(info.num_arcs);
        ut_map_region region;
        ut_map_region_get(map, &region);
        sum.map_memory_bytes = static_cast<size_t>(region.memory_bytes);
        ut_map_close(map);
    }
    std::string err = out.open(blob_path);
    if (err.empty()) {
        out.stream().write(reinterpret_cast<const char *>(blob.data()), static_cast<std::streamsize>(blob.size()));
        err = out.finish_writing();
    }
    if (!err.empty()) throw Error(err);
    return sum;
}

}  // namespace extract
}  // namespace ut
