// utrench-report: the evaluation report of a replay run (and, with --sim, of the trench
// classification against the simulator's truth).
#include <iostream>
#include <string>

#include "urbantrench_tools/cli.hpp"

#include "plot_common.hpp"
#include "report.hpp"

namespace {

const char *const kUsage =
    "usage: utrench-report --replay DIR [--sim DIR] [--credit TEXT] -o OUTDIR\n"
    "                      [--al-h M] [--al-v M] [--al-3d M] [--range M|auto] [--bin M]\n"
    "                      [--extra-epochs FILE]... [--extra-note TEXT]...\n"
    "  --replay  utrench-replay output folder (epochs.csv; satellites.csv and summary.csv if present)\n"
    "  --sim     utrench-sim output folder (sat_truth.csv): adds the trench confusion matrix\n"
    "  --extra-epochs  epochs.csv-format file of another solver (utrench-rtkpos output), repeatable: its\n"
    "            modes join the accuracy table, CDFs and summary; availability over the replay's epochs\n"
    "  --extra-note    a line under the accuracy table (e.g. the other solver's settings), repeatable\n"
    "  --credit  data credit line printed under every figure and at the end of report.md\n"
    "  --al-*    alert limits in m (default 40 horizontal, 50 vertical, 50 3D)\n"
    "  --range   Stanford axis end in m (default max(60, 1.5 AL)) or 'auto'; --bin histogram bin (default "
    "0.5 m)\n"
    "Writes OUTDIR/report.md, summary.csv, summary.json, cdf_*.png/svg, stanford_*.png/svg/_regions.*,\n"
    "confusion.csv (with --sim).\n";

using ut::cli::UsageError;

int run(int argc, char **argv) {
    ut_report::ReportOptions opt;
    ut::cli::Args args(argc, argv);
    while (args.next()) {
        if (args.is("-h") || args.is("--help")) {
            std::cout << kUsage;
            return 0;
        } else if (args.is("--replay")) {
            opt.replay_dir = args.value();
        } else if (args.is("--sim")) {
            opt.sim_dir = args.value();
        } else if (args.is("--extra-epochs")) {
            opt.extra_epochs.push_back(args.value());
        } else if (args.is("--extra-note")) {
            opt.extra_notes.push_back(args.value());
        } else if (args.is("--credit")) {
            opt.credit = args.value();
        } else if (args.is("-o") || args.is("--output")) {
            opt.out_dir = args.value();
        } else if (args.is("--al-h")) {
            opt.al_h_m = args.positive();
        } else if (args.is("--al-v")) {
            opt.al_v_m = args.positive();
        } else if (args.is("--al-3d")) {
            opt.al_3d_m = args.positive();
        } else if (args.is("--range")) {
            opt.stanford_range_set = true;
            const std::string v = args.value();
            if (v == "auto")
                opt.stanford_range_m = 0.0;
            else if (!ut::cli::parse_number(v, &opt.stanford_range_m) || !(opt.stanford_range_m > 0.0))
                throw UsageError{"--range: '" + v + "' is not a positive number or 'auto'"};
        } else if (args.is("--bin")) {
            opt.bin_m = args.positive();
        } else {
            args.unknown();
        }
    }
    if (opt.replay_dir.empty()) throw UsageError{"missing --replay DIR"};
    if (opt.out_dir.empty()) throw UsageError{"missing -o OUTDIR"};
    const int warnings = ut_report::run_report(opt, std::cerr);
    if (warnings > 0) std::cerr << "utrench-report: " << warnings << " warning(s)\n";
    return 0;
}

}  // namespace

int main(int argc, char **argv) {
    return ut::cli::guarded_main("utrench-report", kUsage, 2, argc, argv, run,
                                 ut_report::release_font_caches);
}
