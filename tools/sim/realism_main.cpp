// utrench-sim-realism: the figures of the realism check (realism.hpp) of one drive, real
// or simulated, as one CSV row per time window.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <optional>
#include <string>
#include <vector>

#include "urbantrench_tools/cli.hpp"

#include "output.hpp"
#include "realism.hpp"
#include "ut/gnss/rinex_nav.hpp"

namespace {

const char *kUsage =
    "usage: utrench-sim-realism --obs OBS --nav NAV [--nav NAV...] --truth TRUTH [--truth-start WEEK,TOW]\n"
    "           [--epochs REPLAY/epochs.csv] [--rtklib RTKPOS.csv] [--systems GR] [--elevation-mask-deg 10]\n"
    "           [--window NAME:FROM_S:TO_S ...] [--label L] [--header] [--ranges-out FILE.csv]\n"
    "Windows are seconds after the first observation epoch (default all:0:1e9). One CSV row per\n"
    "window on stdout: label,window,epochs, standard mode solved/h50/h95 (from --epochs),\n"
    "RTKLIB solved/availability/h50/h95 (from --rtklib), range errors (share over 10/30/100 m,\n"
    "median satellites over 10 m per epoch, median |error| and count per C/N0 band).\n";

[[noreturn]] void usage_error(const std::string &msg) {
    throw ut::cli::UsageError{msg};
}

std::string num(double v, int decimals) {
    if (!std::isfinite(v)) return "";
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
    return buf;
}

int run(int argc, char **argv) {
    {
        std::string obs_path, truth_path, epochs_path, rtklib_path, label = "drive", ranges_out;
        std::vector<std::string> navs;
        std::vector<ut::gnss::System> systems = {ut::gnss::System::Gps, ut::gnss::System::Glonass};
        double mask_deg = 10.0;
        bool header = false;
        std::optional<ut::gnss::GpsTime> truth_start;
        struct Window {
            std::string name;
            double from_s, to_s;
        };
        std::vector<Window> windows;
        ut::cli::Args args(argc, argv);
        while (args.next()) {
            const std::string &a = args.option();
            if (a == "-h" || a == "--help") {
                std::printf("%s", kUsage);
                return 0;
            } else if (a == "--obs")
                obs_path = args.value();
            else if (a == "--nav")
                navs.push_back(args.value());
            else if (a == "--truth")
                truth_path = args.value();
            else if (a == "--truth-start") {
                int w = 0;
                double tow = 0;
                args.week_tow(&w, &tow);
                truth_start = ut::gnss::GpsTime{w, tow};
            } else if (a == "--epochs")
                epochs_path = args.value();
            else if (a == "--rtklib")
                rtklib_path = args.value();
            else if (a == "--systems") {
                systems.clear();
                for (char c : args.value()) {
                    const auto s = ut::gnss::system_from_letter(c);
                    if (!s || c == ' ') usage_error(std::string("--systems: unknown letter '") + c + "'");
                    systems.push_back(*s);
                }
            } else if (a == "--elevation-mask-deg")
                mask_deg = args.number_in(0.0, 89.9);
            else if (a == "--window") {
                const std::string v = args.value();
                const auto c1 = v.find(':'), c2 = v.rfind(':');
                if (c1 == std::string::npos || c1 == c2) usage_error("--window wants NAME:FROM_S:TO_S");
                double from = 0.0, to = 0.0;
                if (!ut::cli::parse_number(v.substr(c1 + 1, c2 - c1 - 1), &from) ||
                    !ut::cli::parse_number(v.substr(c2 + 1), &to) || !(to > from))
                    usage_error("--window wants NAME:FROM_S:TO_S with FROM < TO, got '" + v + "'");
                windows.push_back({v.substr(0, c1), from, to});
            } else if (a == "--label")
                label = args.value();
            else if (a == "--header")
                header = true;
            else if (a == "--ranges-out")
                ranges_out = args.value();
            else
                usage_error("unknown option '" + a + "'");
        }
        if (obs_path.empty() || navs.empty() || truth_path.empty())
            usage_error("--obs, --nav and --truth are required");
        if (windows.empty()) windows.push_back({"all", 0.0, 1e9});

        ut::gnss::Diagnostics diag;
        const ut::gnss::ObsFile obs = ut::gnss::read_rinex_obs(obs_path, {}, &diag);
        if (obs.epochs.empty()) throw std::runtime_error("no observation epoch in '" + obs_path + "'");
        ut::gnss::EphemerisStore store;
        for (const auto &p : navs) store.add(ut::gnss::read_rinex_nav(p, &diag));
        ut::gnss::TruthReadOptions topt;
        topt.point3_start =
            truth_start ? truth_start : std::optional<ut::gnss::GpsTime>(obs.epochs.front().time);
        const ut::gnss::Truth truth = ut::gnss::read_truth(truth_path, topt, &diag);
        if (truth.samples.empty()) throw std::runtime_error("no truth sample in '" + truth_path + "'");
        const ut::gnss::GpsTime t0 = obs.epochs.front().time;
        const auto ranges = ut::sim::range_errors(obs, store, truth, systems, mask_deg);
        std::vector<double> epoch_t;
        for (const auto &e : obs.epochs) epoch_t.push_back(e.time - t0);
        const auto standard = epochs_path.empty() ? std::vector<ut::sim::PositionRow>{}
                                                  : ut::sim::read_position_rows(epochs_path, "standard", t0);
        const auto rtk = rtklib_path.empty() ? std::vector<ut::sim::PositionRow>{}
                                             : ut::sim::read_position_rows(rtklib_path, "rtklib", t0);
        if (!ranges_out.empty()) {
            std::string text = "t_s,sat,el_deg,cn0_dbhz,error_m\n";
            for (const auto &s : ranges)
                text += num(s.t_s, 3) + "," + s.sat.str() + "," + num(s.el_deg, 2) + "," +
                        num(s.cn0_dbhz, 1) + "," + num(s.error_m, 3) + "\n";
            ut::sim::write_file_atomic(ranges_out, text);
        }
        if (header)
            std::printf(
                "label,window,epochs,std_solved,std_h50_m,std_h95_m,rtk_solved,rtk_avail,rtk_h50_m,rtk_h95_m,"
                "ranges,over10,over30,over100,sats_over10_epoch,"
                "med_lt25_m,med_25_32_m,med_32_38_m,med_38_44_m,med_ge44_m,n_lt25,n_25_32,n_32_38,n_38_44,n_"
                "ge44\n");
        for (const auto &w : windows) {
            const auto f = ut::sim::realism_figures(epoch_t, ranges, standard, rtk, w.from_s, w.to_s);
            std::string row = label + "," + w.name + "," + std::to_string(f.epochs) + "," +
                              std::to_string(f.standard_solved) + "," + num(f.standard_h50_m, 2) + "," +
                              num(f.standard_h95_m, 2) + "," + std::to_string(f.rtklib_solved) + "," +
                              num(f.rtklib_availability, 4) + "," + num(f.rtklib_h50_m, 2) + "," +
                              num(f.rtklib_h95_m, 2) + "," + std::to_string(f.ranges) + "," +
                              num(f.share_over_10, 4) + "," + num(f.share_over_30, 4) + "," +
                              num(f.share_over_100, 4) + "," + num(f.over10_per_epoch_median, 1);
            for (const auto &b : f.bands) row += "," + num(b.median_abs_m, 2);
            for (const auto &b : f.bands) row += "," + std::to_string(b.count);
            std::printf("%s\n", row.c_str());
        }
        if (diag.warning_count)
            std::fprintf(stderr, "utrench-sim-realism: %zu input warning(s)\n", diag.warning_count);
        return 0;
    }
}

}  // namespace

int main(int argc, char **argv) {
    return ut::cli::guarded_main("utrench-sim-realism", kUsage, 2, argc, argv, run);
}
