// utrench-merge: one trench map from the tile maps of utrench-extract --tile/--bbox.
#include <cstdio>
#include <fstream>
#include <string>
#include <sys/stat.h>
#include <vector>

#include "urbantrench/extract/extract.hpp"
#include "urbantrench_tools/cli.hpp"
#include "urbantrench_tools/safe_output.hpp"

#ifndef UT_SOFTWARE_VERSION
#define UT_SOFTWARE_VERSION "unknown"
#endif

namespace {

const char *kUsage =
    "usage: utrench-merge -o MAP.gpkg TILE.gpkg... [--list FILE] [-q]\n"
    "\n"
    "Merges tile maps made by utrench-extract --tile Z/X/Y (or --bbox) into one trench map: every\n"
    "tile's arcs, one R-tree, the common metadata and every tile listed (merge.tile.NNNNNN,\n"
    "ut_inputs role 'tile'). Refused, with nothing written: a map that is not a tile, tiles whose\n"
    "regions overlap, an arc id in two tiles, tiles made with different parameters, metric CRS or\n"
    "map layout.\n"
    "  -o, --output FILE.gpkg  the merged map (temp file, then renamed)\n"
    "  --list FILE             also the tile maps named in FILE, one path per line\n"
    "  -q, --quiet             no summary\n"
    "Exit status: 0 merged, 1 refused or failed (message on stderr), 2 bad command line.\n";

const char *kUsageHint = "(see utrench-merge --help)\n";

int run(int argc, char **argv) {
    std::string output;
    std::vector<std::string> inputs;
    bool quiet = false;
    ut::cli::Args args(argc, argv);
    while (args.next()) {
        const std::string a = args.option();
        if (a == "-h" || a == "--help") {
            std::fputs(kUsage, stdout);
            return 0;
        } else if (a == "--version") {
            std::printf("utrench-merge %s\n", UT_SOFTWARE_VERSION);
            return 0;
        } else if (a == "-o" || a == "--output") {
            output = args.value("-o needs a file name");
        } else if (a == "--list") {  // may be given more than once
            const std::string path = args.value("--list needs a file");
            std::ifstream list(path);
            if (!list) throw ut::cli::UsageError{"cannot read the list '" + path + "'"};
            std::string line;
            while (std::getline(list, line))
                if (!line.empty() && line[0] != '#') inputs.push_back(line);
        } else if (a == "-q" || a == "--quiet") {
            quiet = true;
        } else if (!a.empty() && a[0] == '-') {
            throw ut::cli::UsageError{"unknown option '" + a + "'"};
        } else {
            inputs.push_back(a);
        }
    }
    if (output.empty()) throw ut::cli::UsageError{"no output given (-o MAP.gpkg)"};
    if (inputs.empty()) throw ut::cli::UsageError{"no tile maps given"};
    try {
        const ut::extract::MergeSummary s = ut::extract::merge_trench_maps(inputs, output);
        if (!quiet)
            std::fprintf(stderr, "utrench-merge: wrote %s: %zu arcs from %zu tiles (%zu empty)\n",
                         output.c_str(), s.arcs, s.tiles, s.empty_tiles);
        return 0;
    } catch (const std::exception &e) {
        struct stat st;
        std::fprintf(stderr, "utrench-merge: error: %s\nutrench-merge: no map written%s\n", e.what(),
                     ::stat(output.c_str(), &st) == 0 ? " (the existing output left as it was)" : "");
        return 1;
    }
}

}  // namespace

// A bad command line: the message and kUsageHint, exit 2; the signal cleanup is installed first.
int main(int argc, char **argv) {
    return ut::cli::guarded_main("utrench-merge", kUsageHint, 2, argc, argv, run);
}
