// utrench-map-blob: a trench map GeoPackage (utrench-extract, utrench-merge) as a UTB blob for
// firmware without SQLite (docs/map-blob.md, ut_map_from_blob), without extracting again; or
// the header and checks of an existing blob.
#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "map/map_blob.hpp"
#include "urbantrench/extract/extract.hpp"
#include "urbantrench/ut.h"
#include "urbantrench_tools/safe_output.hpp"

#ifndef UT_SOFTWARE_VERSION
#define UT_SOFTWARE_VERSION "unknown"
#endif

namespace {

const char *kUsage =
    "usage: utrench-map-blob MAP.gpkg OUT.utb [-q]\n"
    "       utrench-map-blob --info BLOB.utb\n"
    "\n"
    "Writes the trench map MAP.gpkg as a UTB blob (docs/map-blob.md), which ut_map_from_blob()\n"
    "and ut_map_from_blob_in() load with no SQLite and no file system: the arcs, their vertices\n"
    "and openings as the SDK's GeoPackage reader loads them (with every check of ut_map_open),\n"
    "the map's layout version and the file's SHA-256. OUT.utb is written to a temp file, then\n"
    "renamed (a device, FIFO or folder: refused). The same blob as utrench-extract --blob.\n"
    "  --info BLOB.utb   print a blob's header and whether the SDK accepts it (exit 1 if not)\n"
    "  -q, --quiet       no summary\n"
    "Exit status: 0 written (or accepted), 1 failed (message on stderr), 2 bad command line.\n";

int usage_error(const std::string &msg) {
    std::fprintf(stderr, "utrench-map-blob: %s\n(see utrench-map-blob --help)\n", msg.c_str());
    return 2;
}

int info(const std::string &path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        std::fprintf(stderr, "utrench-map-blob: cannot read '%s'\n", path.c_str());
        return 1;
    }
    const std::vector<unsigned char> blob((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    ut::map::BlobHeader h;
    ut_status s = ut::map::read_blob_header(blob.data(), blob.size(), &h);
    if (s == UT_OK) {
        std::printf("format %u.%u, header %u bytes, total %llu bytes (file %zu), crc32 %08x\n", h.format_major,
                    h.format_minor, h.header_size, static_cast<unsigned long long>(h.total_size), blob.size(),
                    h.crc32);
        std::printf("map layout %u.%u, %llu arcs, %llu vertices, %llu openings\n", h.layout_major, h.layout_minor,
                    static_cast<unsigned long long>(h.num_arcs), static_cast<unsigned long long>(h.num_vertices),
                    static_cast<unsigned long long>(h.num_openings));
        std::printf("source sha256 ");
        for (unsigned char c : h.source_sha256) std::printf("%02x", c);
        std::printf("\n");
        size_t bytes = 0;
        s = ut_map_from_blob_memory_size(blob.data(), blob.size(), &bytes);
        if (s == UT_OK) std::printf("ut_map_from_blob_in needs %zu bytes here\n", bytes);
    }
    if (s != UT_OK) {
        std::fprintf(stderr, "utrench-map-blob: '%s' is refused: %s\n", path.c_str(), ut_status_str(s));
        return 1;
    }
    return 0;
}

}  // namespace

int main(int argc, char **argv) {
    ut::io::install_signal_cleanup();
    std::vector<std::string> paths;
    std::string info_path;
    bool quiet = false;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "-h" || a == "--help") {
            std::fputs(kUsage, stdout);
            return 0;
        } else if (a == "--version") {
            std::printf("utrench-map-blob %s\n", UT_SOFTWARE_VERSION);
            return 0;
        } else if (a == "--info") {
            if (i + 1 >= argc) return usage_error("--info needs a blob");
            info_path = argv[++i];
        } else if (a == "-q" || a == "--quiet") {
            quiet = true;
        } else if (!a.empty() && a[0] == '-') {
            return usage_error("unknown option '" + a + "'");
        } else {
            paths.push_back(a);
        }
    }
    if (!info_path.empty()) return paths.empty() ? info(info_path) : usage_error("--info takes no other file");
    if (paths.size() != 2) return usage_error("give the map and the blob: MAP.gpkg OUT.utb");
    try {
        const ut::extract::BlobSummary s = ut::extract::write_map_blob(paths[0], paths[1]);
        if (!quiet)
            std::fprintf(stderr, "utrench-map-blob: wrote %s: %zu arcs, %zu bytes (%.1f per arc); ut_map_from_blob_in "
                                 "needs %zu bytes here\n",
                         paths[1].c_str(), s.arcs, s.bytes, s.arcs ? static_cast<double>(s.bytes) / static_cast<double>(s.arcs) : 0.0,
                         s.map_memory_bytes);
        return 0;
    } catch (const std::exception &e) {
        std::fprintf(stderr, "utrench-map-blob: error: %s; no blob written\n", e.what());
        return 1;
    }
}
