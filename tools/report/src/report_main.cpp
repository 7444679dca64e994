// utrench-report: the evaluation report of a replay run (and, with --sim, of the trench
// classification against the simulator's truth).
#include <cmath>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <string>

#include "cli.hpp"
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

using ut_report::Fatal;

int run(int argc, char **argv) {
    ut_report::ReportOptions opt;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "-h" || a == "--help") {
            std::cout << kUsage;
            return 0;
        }
        if (i + 1 >= argc) throw Fatal{"option " + a + " needs a value (or is unknown)"};
        const std::string v = argv[++i];
        const auto number = [&](double *out) {
            char *end = nullptr;
            const double x = std::strtod(v.c_str(), &end);
            if (end == v.c_str() || *end != '\0' || !std::isfinite(x) || !(x > 0.0))
                throw Fatal{"option " + a + ": '" + v + "' is not a positive number"};
            *out = x;
        };
        if (a == "--replay")
            opt.replay_dir = v;
        else if (a == "--sim")
            opt.sim_dir = v;
        else if (a == "--extra-epochs")
            opt.extra_epochs.push_back(v);
        else if (a == "--extra-note")
            opt.extra_notes.push_back(v);
        else if (a == "--credit")
            opt.credit = v;
        else if (a == "-o" || a == "--output")
            opt.out_dir = v;
        else if (a == "--al-h")
            number(&opt.al_h_m);
        else if (a == "--al-v")
            number(&opt.al_v_m);
        else if (a == "--al-3d")
            number(&opt.al_3d_m);
        else if (a == "--range") {
            opt.stanford_range_set = true;
            if (v == "auto")
                opt.stanford_range_m = 0.0;
            else
                number(&opt.stanford_range_m);
        } else if (a == "--bin")
            number(&opt.bin_m);
        else
            throw Fatal{"unknown option " + a};
    }
    if (opt.replay_dir.empty()) throw Fatal{"missing --replay DIR"};
    if (opt.out_dir.empty()) throw Fatal{"missing -o OUTDIR"};
    const int warnings = ut_report::run_report(opt, std::cerr);
    if (warnings > 0) std::cerr << "utrench-report: " << warnings << " warning(s)\n";
    return 0;
}

}  // namespace

int main(int argc, char **argv) {
    return ut_report::guarded_main("utrench-report", kUsage, argc, argv, run, ut_report::release_font_caches);
}
