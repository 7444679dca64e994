// utrench-stanford: Stanford diagram (PNG + SVG + region counts) from (error, PL) pairs or
// from the replay's epochs.csv.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <string>
#include <sys/stat.h>

#include "urbantrench_tools/cli.hpp"
#include "plot_common.hpp"
#include "replay_data.hpp"
#include "stanford.hpp"
#include "table_io.hpp"

namespace {

const char *const kUsage =
    "usage: utrench-stanford (--pairs FILE [--error-col NAME] [--pl-col NAME]\n"
    "                        | --epochs FILE|DIR --mode MODE [--component horizontal|vertical|3d]\n"
    "                          [--pl hpl|vpl|utpl_h|utpl_v|utpl_3d])\n"
    "                        -o OUT_STEM [--title TEXT] [--credit TEXT] [--al M] [--range M|auto]\n"
    "                        [--bin M] [--width PX] [--height PX] [--x-label TEXT] [--y-label TEXT]\n"
    "Writes OUT_STEM.png, OUT_STEM.svg, OUT_STEM_regions.csv, OUT_STEM_regions.json.\n"
    "  --pairs      CSV with one row per epoch; columns error_m,pl_m unless --error-col/--pl-col\n"
    "  --epochs     utrench-replay epochs.csv (or its folder); --mode "
    "standard|los-only|corrected|probabilistic\n"
    "  --component  error component (default horizontal); --pl default hpl / vpl / utpl_3d\n"
    "  --al         alert limit in m (default 40 horizontal, 50 vertical and 3D; 40 for --pairs)\n"
    "  --range      axis end in m for both axes (default 60), or 'auto'\n"
    "  --bin        histogram bin in m (default 0.5)\n";

using ut::cli::UsageError;

bool is_directory(const std::string &path) {
    struct stat st {};
    return ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

int run(int argc, char **argv) {
    using namespace ut_report;
    std::string pairs_path, epochs_path, mode, out_stem, error_col = "error_m", pl_col = "pl_m";
    std::string component_arg = "horizontal", pl_arg;
    StanfordOptions opt;
    opt.title.clear();
    bool al_given = false;
    std::string x_label, y_label;
    ut::cli::Args args(argc, argv);
    while (args.next()) {
        if (args.is("-h") || args.is("--help")) {
            std::cout << kUsage;
            return 0;
        } else if (args.is("--pairs")) {
            pairs_path = args.value();
        } else if (args.is("--epochs")) {
            epochs_path = args.value();
        } else if (args.is("--mode")) {
            mode = args.value();
        } else if (args.is("--component")) {
            component_arg = args.value();
        } else if (args.is("--pl")) {
            pl_arg = args.value();
        } else if (args.is("--error-col")) {
            error_col = args.value();
        } else if (args.is("--pl-col")) {
            pl_col = args.value();
        } else if (args.is("-o") || args.is("--output")) {
            out_stem = args.value();
        } else if (args.is("--title")) {
            opt.title = args.value();
        } else if (args.is("--credit")) {
            opt.credit = args.value();
        } else if (args.is("--x-label")) {
            x_label = args.value();
        } else if (args.is("--y-label")) {
            y_label = args.value();
        } else if (args.is("--al")) {
            opt.alert_limit_m = args.number();
            al_given = true;
        } else if (args.is("--range")) {
            const std::string v = args.value();
            if (v == "auto")
                opt.axis_max_m = 0.0;
            else if (!ut::cli::parse_number(v, &opt.axis_max_m) || !(opt.axis_max_m > 0.0))
                throw UsageError{"--range must be > 0 or 'auto'"};
        } else if (args.is("--bin")) {
            opt.bin_m = args.number();
        } else if (args.is("--width")) {
            opt.width_px = static_cast<int>(args.integer_in(1, 100000));
        } else if (args.is("--height")) {
            opt.height_px = static_cast<int>(args.integer_in(1, 100000));
        } else {
            args.unknown();
        }
    }
    if (out_stem.empty()) throw UsageError{"missing -o OUT_STEM"};
    if (pairs_path.empty() == epochs_path.empty())
        throw UsageError{"give exactly one of --pairs or --epochs"};
    for (const char *ext : {".png", ".svg"}) {
        const std::string e = ext;
        if (out_stem.size() > e.size() && out_stem.compare(out_stem.size() - e.size(), e.size(), e) == 0)
            out_stem.erase(out_stem.size() - e.size());
    }

    std::vector<ErrorPlPair> pairs;
    long long skipped = 0;
    if (!pairs_path.empty()) {
        const CsvTable t = CsvTable::read(pairs_path);
        const std::size_t ce = t.column(error_col), cp = t.column(pl_col);
        for (std::size_t r = 0; r < t.row_count(); ++r) {
            const double e = t.number(r, ce), p = t.number(r, cp);
            if (!std::isfinite(e) || !std::isfinite(p) || e < 0.0 || p < 0.0 || e > kMaxPlausibleM ||
                p > kMaxPlausibleM) {
                ++skipped;
                continue;
            }
            pairs.push_back({e, p});
        }
        if (opt.title.empty()) opt.title = "Stanford diagram";
        if (skipped > 0)
            std::cerr << "utrench-stanford: warning: " << skipped
                      << " rows skipped (empty, negative or implausible (> 1e7 m) value)\n";
    } else {
        if (mode.empty()) throw UsageError{"--epochs needs --mode"};
        ErrorComponent component;
        if (!parse_component(component_arg, &component))
            throw UsageError{"unknown --component '" + component_arg + "'"};
        PlKind pl = default_pl(component);
        if (!pl_arg.empty() && !parse_pl_kind(pl_arg, &pl)) throw UsageError{"unknown --pl '" + pl_arg + "'"};
        if (!al_given) opt.alert_limit_m = default_alert_limit_m(component);
        const std::string path = is_directory(epochs_path) ? epochs_path + "/epochs.csv" : epochs_path;
        if (!valid_mode_name(mode)) throw UsageError{"--mode '" + mode + "' is not a mode name"};
        EpochRejects rejects;
        const PairSelection sel = select_pairs(load_epochs(path, &rejects), mode, component, pl);
        if (rejects.total() > 0)
            std::cerr << "utrench-stanford: warning: " << path << ": " << rejects.summary() << "\n";
        if (sel.mode_epochs == 0) throw UsageError{path + ": no epochs of mode '" + mode + "'"};
        pairs = sel.pairs;
        opt.no_solution_epochs = sel.no_solution;
        const std::string comp = component_word(component);
        opt.error_label = comp == "3d" ? "3D position error"
                                       : (comp == "horizontal" ? "Horizontal" : "Vertical") +
                                             std::string(" position error");
        std::string pl_name = pl_word(pl);
        for (char &c : pl_name)
            c = static_cast<char>(c == '_' ? ' ' : std::toupper(static_cast<unsigned char>(c)));
        opt.pl_label = pl_name;
        if (opt.title.empty())
            opt.title = "Stanford diagram, " + mode + " mode: " + pl_name + " vs " + comp + " error";
        if (sel.missing_value > 0)
            std::cerr << "utrench-stanford: warning: " << sel.missing_value << " solved epochs skipped (no "
                      << pl_column(pl) << " or no error)\n";
    }
    if (!x_label.empty()) opt.error_label = x_label;
    if (!y_label.empty()) opt.pl_label = y_label;
    if (pairs.empty())
        std::cerr << "utrench-stanford: warning: no epochs to plot; the diagram will be empty\n";

    const StanfordResult res = write_stanford(pairs, opt, out_stem);
    for (const std::string &w : res.warnings) std::cerr << "utrench-stanford: warning: " << w << "\n";
    const RegionCounts &c = res.counts;
    std::cout << "epochs " << c.total() << "  nominal " << c.of(Region::kNominal) << "  mi "
              << c.of(Region::kMisleading) << "  hmi " << c.of(Region::kHazardous) << "  unavailable "
              << c.of(Region::kUnavailable) << "  unavailable_mi " << c.of(Region::kUnavailableMisleading)
              << "\n";
    std::cout << "wrote " << out_stem << ".png .svg _regions.csv _regions.json\n";
    return 0;
}

}  // namespace

int main(int argc, char **argv) {
    return ut::cli::guarded_main("utrench-stanford", kUsage, 2, argc, argv, run,
                                 ut_report::release_font_caches);
}
