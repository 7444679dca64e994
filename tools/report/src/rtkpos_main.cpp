// utrench-rtkpos: an RTKLIB solution (.pos) as rows of the replay's epochs.csv, with
// errors against the reference trajectory, for utrench-report --extra-epochs.
#include <cstdio>
#include <exception>
#include <iostream>
#include <map>
#include <optional>
#include <string>

#include "urbantrench_tools/cli.hpp"

#include "rtklib_pos.hpp"
#include "table_io.hpp"

namespace {

const char *const kUsage =
    "usage: utrench-rtkpos --pos FILE.pos [--truth FILE] [--truth-start WEEK,TOW] [--mode NAME] -o OUT.csv\n"
    "  --pos          rnx2rtkp/rtkpost output, out-solformat xyz or llh (deg or dms), GPST/UTC/JST,\n"
    "                 calendar or week/tow times\n"
    "  --truth        reference trajectory (smartLoc point3, truth CSV, ECEF CSV); without it err_* stay "
    "empty\n"
    "  --truth-start  GPS week and TOW of point3 t = 0 (default: the .pos header's obs start)\n"
    "  --mode         mode name of the rows (default rtklib)\n"
    "Writes OUT.csv in the epochs.csv format: one row per RTKLIB solution, status ok, PL fields empty.\n";

using ut::cli::UsageError;

int run(int argc, char **argv) {
    std::string pos_path, truth_path, out_path, mode = "rtklib";
    std::optional<ut::gnss::GpsTime> truth_start;
    ut::cli::Args args(argc, argv);
    while (args.next()) {
        if (args.is("-h") || args.is("--help")) {
            std::cout << kUsage;
            return 0;
        } else if (args.is("--pos")) {
            pos_path = args.value();
        } else if (args.is("--truth")) {
            truth_path = args.value();
        } else if (args.is("-o") || args.is("--output")) {
            out_path = args.value();
        } else if (args.is("--mode")) {
            mode = args.value();
            if (mode.empty() || mode.find_first_of(",\"\n") != std::string::npos)
                throw UsageError{"--mode: bad name '" + mode + "'"};
        } else if (args.is("--truth-start")) {
            ut::gnss::GpsTime t;
            t.week = 0;
            t.tow_s = 0.0;
            args.week_tow(&t.week, &t.tow_s);
            truth_start = t;
        } else {
            args.unknown();
        }
    }
    if (pos_path.empty()) throw UsageError{"missing --pos FILE"};
    if (out_path.empty()) throw UsageError{"missing -o OUT.csv"};

    ut::gnss::Diagnostics pos_diag;
    const ut_report::PosFile pos = ut_report::read_pos(pos_path, &pos_diag);
    if (pos_diag.warning_count > 0)
        std::cerr << "utrench-rtkpos: " << pos_diag.warning_count << " line(s) skipped\n"
                  << pos_diag.summary(5);

    ut::gnss::Truth truth;
    ut::gnss::Diagnostics truth_diag;
    if (!truth_path.empty()) {
        ut::gnss::TruthReadOptions topt;
        topt.point3_start = truth_start ? truth_start : pos.obs_start;
        truth = ut::gnss::read_truth(truth_path, topt, &truth_diag);
        if (truth_diag.warning_count > 0)
            std::cerr << "utrench-rtkpos: truth: " << truth_diag.warning_count << " warning(s)\n"
                      << truth_diag.summary(5);
        if (truth.samples.empty()) throw std::runtime_error(truth_path + ": no usable truth samples");
    }
    const ut_report::PosConversion c =
        ut_report::pos_to_epochs_csv(pos, truth_path.empty() ? nullptr : &truth, mode);
    ut_report::write_file_atomic(out_path, c.csv);
    std::map<int, long long> by_q;
    for (const ut_report::PosEpoch &e : pos.epochs) ++by_q[e.quality];
    std::cerr << "utrench-rtkpos: wrote " << out_path << ": " << c.rows << " solutions";
    for (const auto &q : by_q)
        std::cerr << (q.first == by_q.begin()->first ? " (" : ", ") << "Q" << q.first << ": " << q.second;
    std::cerr << (by_q.empty() ? "" : ")");
    if (!truth_path.empty()) std::cerr << ", " << c.with_truth << " with truth";
    std::cerr << "\n";
    const int warnings = static_cast<int>(pos_diag.warning_count);
    return warnings > 0 && c.rows == 0 ? 1 : 0;
}

}  // namespace

int main(int argc, char **argv) {
    return ut::cli::guarded_main("utrench-rtkpos", kUsage, 2, argc, argv, run);
}
