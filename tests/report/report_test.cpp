// The report on a tiny hand-made replay folder: availability, percentiles and integrity
// rates worked out by hand; the confusion matrix on a hand-made join.
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <sys/stat.h>

#include "replay_data.hpp"
#include "report.hpp"
#include "test_files.hpp"

namespace {

constexpr double kTolM = 1e-3;  // the CSV carries millimetres

const char *const kEpochsHeader =
    "gps_week,tow_s,mode,status,lat_deg,lon_deg,height_m,num_used,hpl_m,vpl_m,utpl_3d_m,utpl_h_m,utpl_v_m,"
    "arc_id,"
    "err_e_m,err_n_m,err_u_m,err_h_m,err_3d_m\n";

// standard: seven epochs, one without a solution, one solved without truth. Horizontal / up / 3D errors are
// Pythagorean triples so a swapped column would show: (h, u, 3d) =
// (1,0,1) (3,4,5) (5,12,13) (6,8,10) (8,15,17).
// probabilistic: two epochs with UTPL, errors h = 2 and 50 (u = 0).
std::string tiny_epochs_csv() {
    std::string s = kEpochsHeader;
    s += "2300,1000.000,standard,ok,48.8,2.3,40,8,5.0,9,,,,7,1,0,0,1,1\n";
    s += "2300,1000.000,probabilistic,ok,48.8,2.3,40,8,5.0,9,12.0,10.0,9.0,7,2,0,0,2,2\n";
    s += "2300,1001.000,standard,ok,48.8,2.3,40,8,3.0,9,,,,7,3,0,4,3,5\n";
    s += "2300,1001.000,probabilistic,ok,48.8,2.3,40,8,60.0,9,60.0,30.0,9.0,7,50,0,0,50,50\n";
    s += "2300,1002.000,standard,ok,48.8,2.3,40,8,45.0,9,,,,7,5,0,-12,5,13\n";
    s += "2300,1003.000,standard,ok,48.8,2.3,40,8,2.0,9,,,,7,6,0,8,6,10\n";
    s += "2300,1004.000,standard,UT_ERR_SOLVE_TOO_FEW_SATELLITES,,,,,,,,,,,,,,,\n";
    s += "2300,1005.000,standard,ok,48.8,2.3,40,8,39.0,9,,,,7,8,0,15,8,17\n";
    s += "2300,1006.000,standard,ok,48.8,2.3,40,8,10.0,9,,,,7,,,,,\n";  // solved, no truth
    return s;
}

// Splits summary.csv into header -> value for the row of one mode (parsed here, not
// with the report's reader).
std::vector<std::pair<std::string, std::string>> summary_row(const std::string &csv,
                                                             const std::string &mode) {
    std::istringstream in(csv);
    std::string header_line, line;
    std::getline(in, header_line);
    const auto split = [](const std::string &l) {
        std::vector<std::string> f;
        std::string cur;
        for (const char c : l) {
            if (c == ',') {
                f.push_back(cur);
                cur.clear();
            } else {
                cur += c;
            }
        }
        f.push_back(cur);
        return f;
    };
    const std::vector<std::string> header = split(header_line);
    while (std::getline(in, line)) {
        const std::vector<std::string> f = split(line);
        if (f.empty() || f[0] != mode) continue;
        std::vector<std::pair<std::string, std::string>> row;
        for (std::size_t i = 0; i < header.size() && i < f.size(); ++i) row.push_back({header[i], f[i]});
        return row;
    }
    return {};
}

double field(const std::vector<std::pair<std::string, std::string>> &row, const std::string &name) {
    for (const auto &kv : row)
        if (kv.first == name) return kv.second.empty() ? std::nan("") : std::stod(kv.second);
    ADD_FAILURE() << "no column " << name;
    return std::nan("");
}

TEST(Report, TinyReplayGivesTheHandComputedNumbers) {
    const std::string replay = ut_report_test::make_temp_dir("replay");
    const std::string out = ut_report_test::make_temp_dir("out") + "/nested/report";
    ut_report_test::write_text(replay + "/epochs.csv", tiny_epochs_csv());
    ut_report::ReportOptions opt;
    opt.replay_dir = replay;
    opt.out_dir = out;
    opt.credit = "Map data (c) OpenStreetMap contributors, ODbL";
    std::ostringstream log;
    ut_report::run_report(opt, log);

    const std::string csv = ut_report_test::read_text(out + "/summary.csv");
    const auto std_row = summary_row(csv, "standard");
    ASSERT_FALSE(std_row.empty()) << csv;
    EXPECT_EQ(field(std_row, "epochs"), 7);
    EXPECT_EQ(field(std_row, "solved"), 6);
    EXPECT_EQ(field(std_row, "with_truth"), 5);
    EXPECT_NEAR(field(std_row, "availability"), 6.0 / 7.0, 1e-6);
    // Sorted h = 1 3 5 6 8, rank p/100 * 4: 50% -> 5; 68% -> 5 + 0.72 * (6 - 5) = 5.72;
    // 95% -> 6 + 0.8 * (8 - 6) = 7.6; max 8.
    EXPECT_NEAR(field(std_row, "h50_m"), 5.0, kTolM);
    EXPECT_NEAR(field(std_row, "h68_m"), 5.72, kTolM);
    EXPECT_NEAR(field(std_row, "h95_m"), 7.6, kTolM);
    EXPECT_NEAR(field(std_row, "hmax_m"), 8.0, kTolM);
    // Sorted 3D = 1 5 10 13 17: 10; 10 + 0.72 * 3 = 12.16; 13 + 0.8 * 4 = 16.2; 17.
    EXPECT_NEAR(field(std_row, "e3d50_m"), 10.0, kTolM);
    EXPECT_NEAR(field(std_row, "e3d68_m"), 12.16, kTolM);
    EXPECT_NEAR(field(std_row, "e3d95_m"), 16.2, kTolM);
    EXPECT_NEAR(field(std_row, "e3dmax_m"), 17.0, kTolM);
    // HPL against h, AL 40: (1,5) nominal, (3,3) MI, (5,45) unavailable, (6,2) MI,
    // (8,39) nominal. Bound failed in 2 of 5, no HMI, PL < AL in 4 of 5.
    EXPECT_EQ(field(std_row, "hpl_epochs"), 5);
    EXPECT_NEAR(field(std_row, "hpl_mi_rate"), 0.4, 1e-6);
    EXPECT_NEAR(field(std_row, "hpl_hmi_rate"), 0.0, 1e-6);
    EXPECT_NEAR(field(std_row, "hpl_available"), 0.8, 1e-6);
    // HPL alone needs no truth: sorted 2 3 5 10 39 45, rank p/100 * 5: 50% -> 5 + 0.5 * 5 = 7.5;
    // 95% -> 39 + 0.75 * 6 = 43.5; below 40 m: 5 of 6.
    EXPECT_EQ(field(std_row, "hpl_pl_epochs"), 6);
    EXPECT_NEAR(field(std_row, "hpl_pl50_m"), 7.5, kTolM);
    EXPECT_NEAR(field(std_row, "hpl_pl95_m"), 43.5, kTolM);
    EXPECT_NEAR(field(std_row, "hpl_pl_below_al"), 5.0 / 6.0, 1e-6);
    EXPECT_EQ(field(std_row, "utpl_h_epochs"), 0);  // standard mode carries no UTPL
    EXPECT_TRUE(std::isnan(field(std_row, "utpl_h_mi_rate")));

    const auto prob = summary_row(csv, "probabilistic");
    ASSERT_FALSE(prob.empty());
    // h = 2, 50: 50% -> 26, 95% -> 2 + 0.95 * 48 = 47.6.
    EXPECT_NEAR(field(prob, "h50_m"), 26.0, kTolM);
    EXPECT_NEAR(field(prob, "h95_m"), 47.6, kTolM);
    // UTPL H: (2,10) nominal, (50,30) HMI. UTPL 3D (AL 50): (2,12) nominal, (50,60) unavailable.
    EXPECT_NEAR(field(prob, "utpl_h_mi_rate"), 0.5, 1e-6);
    EXPECT_NEAR(field(prob, "utpl_h_hmi_rate"), 0.5, 1e-6);
    EXPECT_NEAR(field(prob, "utpl_3d_mi_rate"), 0.0, 1e-6);
    EXPECT_NEAR(field(prob, "utpl_3d_available"), 0.5, 1e-6);

    // The figures the report links exist, and the Markdown shows the same numbers.
    for (const char *f :
         {"report.md", "summary.json", "cdf_h.png", "cdf_h.svg", "stanford_standard_hpl_h.png",
          "stanford_standard_hpl_h.svg", "stanford_probabilistic_utpl_h_h.png",
          "stanford_probabilistic_utpl_3d_3d.png", "stanford_probabilistic_utpl_3d_3d_regions.csv"})
        EXPECT_TRUE(ut_report_test::file_exists(out + "/" + f)) << f;
    EXPECT_FALSE(ut_report_test::file_exists(out + "/stanford_standard_utpl_h_h.png"));
    const std::string md = ut_report_test::read_text(out + "/report.md");
    EXPECT_NE(md.find(" 5.72 |"), std::string::npos) << md;
    EXPECT_NE(md.find(" 85.7% |"), std::string::npos);
    EXPECT_NE(md.find("](stanford_standard_hpl_h.png)"), std::string::npos);
    EXPECT_NE(md.find("Map data (c) OpenStreetMap contributors, ODbL"), std::string::npos);
    EXPECT_EQ(md.find(replay + "/"), std::string::npos) << "images must be linked relatively";

    // Aligned pipes: every line of a table block has the same length.
    std::istringstream lines(md);
    std::string line;
    std::size_t width = 0;
    int table_lines = 0;
    while (std::getline(lines, line)) {
        if (line.empty() || line[0] != '|') {
            width = 0;
            continue;
        }
        ++table_lines;
        if (width == 0) width = line.size();
        EXPECT_EQ(line.size(), width) << line;
    }
    EXPECT_GE(table_lines, 6);
}

TEST(Report, FdeExclusionsAreCountedPerMode) {
    const std::string replay = ut_report_test::make_temp_dir("replay_fde");
    const std::string out = ut_report_test::make_temp_dir("out_fde") + "/report";
    std::string csv = std::string(kEpochsHeader).substr(0, std::string(kEpochsHeader).size() - 1) +
                      ",hpl_classic_m,test_passed,test_statistic,test_threshold,fde_excluded\n";
    csv += "2300,1000.000,standard,ok,48.8,2.3,40,8,5.0,9,,,,7,1,0,0,1,1,4,1,3.2,18.5,2\n";
    csv += "2300,1001.000,standard,ok,48.8,2.3,40,8,5.0,9,,,,7,1,0,0,1,1,4,1,3.2,18.5,0\n";
    csv += "2300,1002.000,standard,ok,48.8,2.3,40,8,5.0,9,,,,7,1,0,0,1,1,4,1,3.2,18.5,1\n";
    csv += "2300,1003.000,standard,integrity_failed,,,,,,,,,,,,,,,,,,,,\n";
    csv += "2300,1000.000,probabilistic,ok,48.8,2.3,40,8,5.0,9,12.0,10.0,9.0,7,2,0,0,2,2,4,1,3.2,18.5,0\n";
    ut_report_test::write_text(replay + "/epochs.csv", csv);
    ut_report::ReportOptions opt;
    opt.replay_dir = replay;
    opt.out_dir = out;
    std::ostringstream log;
    ut_report::run_report(opt, log);
    const std::string summary = ut_report_test::read_text(out + "/summary.csv");
    const auto std_row = summary_row(summary, "standard");
    EXPECT_EQ(field(std_row, "epochs"), 4);
    EXPECT_EQ(field(std_row, "solved"), 3);
    EXPECT_EQ(field(std_row, "fde_exclusions"), 3);
    EXPECT_EQ(field(std_row, "fde_epochs"), 2);
    EXPECT_EQ(field(std_row, "integrity_failed"), 1);
    EXPECT_EQ(field(summary_row(summary, "probabilistic"), "fde_exclusions"), 0);
    EXPECT_NE(ut_report_test::read_text(out + "/report.md").find("FDE excl."), std::string::npos);
}

TEST(Report, ExtraEpochsJoinTheAccuracyTableWithAvailabilityOverTheReplayEpochs) {
    // The tiny replay has 7 distinct epoch times (1000..1006). The other solver solved
    // three of them, with h = 2, 4, 9 (the 4 at 1002.996 s: a time printed rounded, within 5 ms of
    // 1003 s), plus one row at 1100 s, which is no replay epoch.
    // Availability 3 / 7; h50 = 4; h95: rank 0.95 * 2 = 1.9 -> 4 + 0.9 * (9 - 4) = 8.5; 3D = h.
    const std::string replay = ut_report_test::make_temp_dir("replay_extra");
    const std::string out = ut_report_test::make_temp_dir("out_extra");
    ut_report_test::write_text(replay + "/epochs.csv", tiny_epochs_csv());
    std::string extra = kEpochsHeader;
    extra += "2300,1000.000,rtklib,ok,48.8,2.3,40,8,,,,,,,2,0,0,2,2\n";
    extra += "2300,1002.996,rtklib,ok,48.8,2.3,40,8,,,,,,,0,4,0,4,4\n";
    extra += "2300,1006.000,rtklib,ok,48.8,2.3,40,8,,,,,,,9,0,0,9,9\n";
    extra += "2300,1100.000,rtklib,ok,48.8,2.3,40,8,,,,,,,1,0,0,1,1\n";
    ut_report_test::write_text(replay + "/rtklib.csv", extra);
    ut_report::ReportOptions opt;
    opt.replay_dir = replay;
    opt.out_dir = out;
    opt.extra_epochs = {replay + "/rtklib.csv"};
    opt.extra_notes = {"RTKLIB settings: hand-made"};
    std::ostringstream log;
    EXPECT_EQ(ut_report::run_report(opt, log), 1) << log.str();  // the row at 1100 s
    EXPECT_NE(log.str().find("1 rows at times that are not replay epochs"), std::string::npos) << log.str();

    const std::string csv = ut_report_test::read_text(out + "/summary.csv");
    const auto row = summary_row(csv, "rtklib");
    ASSERT_FALSE(row.empty()) << csv;
    EXPECT_EQ(field(row, "epochs"), 7);
    EXPECT_EQ(field(row, "solved"), 3);
    EXPECT_NEAR(field(row, "availability"), 3.0 / 7.0, 1e-6);
    EXPECT_NEAR(field(row, "h50_m"), 4.0, kTolM);
    EXPECT_NEAR(field(row, "h95_m"), 8.5, kTolM);
    EXPECT_NEAR(field(row, "e3dmax_m"), 9.0, kTolM);
    EXPECT_TRUE(std::isnan(field(row, "hpl_mi_rate")));
    // The replay's own modes are unchanged by the extra solver.
    EXPECT_NEAR(field(summary_row(csv, "standard"), "availability"), 6.0 / 7.0, 1e-6);

    const std::string md = ut_report_test::read_text(out + "/report.md");
    const std::size_t accuracy = md.find("## Availability and accuracy");
    const std::size_t pls = md.find("## Protection levels");
    ASSERT_NE(accuracy, std::string::npos);
    ASSERT_NE(pls, std::string::npos);
    const std::size_t rtk_row = md.find("| rtklib ");
    ASSERT_NE(rtk_row, std::string::npos) << md;
    EXPECT_LT(rtk_row, pls);
    const std::string line = md.substr(rtk_row, md.find('\n', rtk_row) - rtk_row);
    EXPECT_NE(line.find(" 42.9% "), std::string::npos) << line;
    EXPECT_NE(md.find("RTKLIB settings: hand-made"), std::string::npos);
    EXPECT_EQ(md.find("rtklib", pls), std::string::npos) << "no rtklib row in the PL / integrity tables";
    EXPECT_TRUE(ut_report_test::read_png_header(out + "/cdf_h.png").valid);
}

TEST(Report, ExtraEpochsWithAModeOfTheReplayAreRefused) {
    const std::string replay = ut_report_test::make_temp_dir("replay_clash");
    ut_report_test::write_text(replay + "/epochs.csv", tiny_epochs_csv());
    ut_report_test::write_text(
        replay + "/other.csv",
        std::string(kEpochsHeader) + "2300,1000.000,standard,ok,48.8,2.3,40,8,,,,,,,2,0,0,2,2\n");
    ut_report::ReportOptions opt;
    opt.replay_dir = replay;
    opt.out_dir = ut_report_test::make_temp_dir("out_clash");
    opt.extra_epochs = {replay + "/other.csv"};
    std::ostringstream log;
    EXPECT_THROW(ut_report::run_report(opt, log), std::runtime_error);
}

TEST(Report, DisagreementWithTheReplaySummaryIsReported) {
    const std::string replay = ut_report_test::make_temp_dir("replay_cross");
    const std::string out = ut_report_test::make_temp_dir("out_cross");
    ut_report_test::write_text(replay + "/epochs.csv", tiny_epochs_csv());
    // standard: availability 6/7 and hmax 8 agree; probabilistic hmax is 50, not 49.
    ut_report_test::write_text(replay + "/summary.csv",
                               "mode,epochs,solved,availability,hmax_m,e3dmax_m\n"
                               "standard,7,6,0.8571,8.000,17.000\n"
                               "probabilistic,2,2,1.0000,49.000,50.000\n");
    ut_report::ReportOptions opt;
    opt.replay_dir = replay;
    opt.out_dir = out;
    std::ostringstream log;
    EXPECT_EQ(ut_report::run_report(opt, log), 1) << log.str();
    const std::string md = ut_report_test::read_text(out + "/report.md");
    EXPECT_NE(md.find("mode probabilistic: replay summary hmax_m = 49.0000, recomputed 50.0000"),
              std::string::npos)
        << md;
    EXPECT_EQ(md.find("mode standard: replay summary"), std::string::npos);
}

TEST(Report, MissingEpochsFileIsAClearError) {
    ut_report::ReportOptions opt;
    opt.replay_dir = ut_report_test::make_temp_dir("empty");
    opt.out_dir = ut_report_test::make_temp_dir("out");
    std::ostringstream log;
    try {
        ut_report::run_report(opt, log);
        FAIL() << "expected an error";
    } catch (const std::runtime_error &e) {
        EXPECT_NE(std::string(e.what()).find("epochs.csv"), std::string::npos) << e.what();
    }
}

// The join, by hand: key (tow_s to the millisecond, sat).
//   100.000 G01 los     / 100.0004 G01 los          -> (los, los)         same millisecond
//   100.000 G02 one     / 100.000 G02 two           -> (one, two)
//   100.000 G03 los     / 100.000 G03 multi         -> (los, multi)       LOS said, truth NLOS
//   101.000 G01 blocked / 101.000 G01 diffracted    -> (blocked, diffracted)
//   101.000 G02 none    / 101.000 G02 los           -> (none, los)
//   101.000 G03 two     / 101.000 G03 two           -> (two, two)
//   101.000 G04 one     / 101.000 G04 los           -> (one, los)         NLOS said, truth LOS
//   102.000 G01 los     / (none)                    -> replay only
//   (none)              / 102.000 G05 blocked, untracked -> not counted
//   (none)              / 102.000 G06 los, tracked  -> truth only
const char *const kSatellites =
    "gps_week,tow_s,sat,az_deg,el_deg,cn0_dbhz,trench_path,p_los,p_one,p_two,extra_path_m,used_standard\n"
    "2300,100.000,G01,10,40,45,los,1,0,0,0,1\n"
    "2300,100.000,G02,10,40,45,one,0,1,0,3.1,1\n"
    "2300,100.000,G03,10,40,45,los,1,0,0,0,1\n"
    "2300,101.000,G01,10,40,45,blocked,0,0,0,,0\n"
    "2300,101.000,G02,10,40,45,none,,,,,1\n"
    "2300,101.000,G03,10,40,45,two,0,0,1,7.5,1\n"
    "2300,101.000,G04,10,40,45,one,0,1,0,2.0,1\n"
    "2300,102.000,G01,10,40,45,los,1,0,0,0,1\n";
const char *const kSatTruth =
    "gps_week,tow_s,sat,az_deg,el_deg,truth_path,extra_path_m,cn0_dbhz,tracked\n"
    "2300,100.0004,G01,10,40,los,0,45,1\n"
    "2300,100.000,G02,10,40,two,6.0,40,1\n"
    "2300,100.000,G03,10,40,multi,9.0,35,1\n"
    "2300,101.000,G01,10,40,diffracted,1.0,30,1\n"
    "2300,101.000,G02,10,40,los,0,45,1\n"
    "2300,101.000,G03,10,40,two,7.5,38,1\n"
    "2300,101.000,G04,10,40,los,0,45,1\n"
    "2300,102.000,G05,10,40,blocked,,,0\n"
    "2300,102.000,G06,10,40,los,0,45,1\n";

TEST(Confusion, HandMadeJoin) {
    const ut_report::ConfusionMatrix m =
        ut_report::confusion_matrix(ut_report::CsvTable::parse(kSatellites, "satellites.csv"),
                                    ut_report::CsvTable::parse(kSatTruth, "sat_truth.csv"));
    // Rows los one two blocked none; columns los one two multi diffracted blocked.
    const std::array<std::array<long long, 6>, 5> expected = {
        {{1, 0, 0, 1, 0, 0}, {1, 0, 1, 0, 0, 0}, {0, 0, 1, 0, 0, 0}, {0, 0, 0, 0, 1, 0}, {1, 0, 0, 0, 0, 0}}};
    EXPECT_EQ(m.count, expected);
    EXPECT_EQ(m.matched, 7);
    EXPECT_EQ(m.replay_only, 1);
    EXPECT_EQ(m.truth_only_tracked, 1);
    EXPECT_EQ(m.unknown_label, 0);
    // Six rows with a trench answer; (los, los) and (two, two) agree.
    EXPECT_NEAR(m.agreement(), 2.0 / 6.0, 1e-12);
    EXPECT_EQ(m.los_but_truth_nlos(), 1);
    EXPECT_EQ(m.nlos_but_truth_los(), 1);
}

TEST(Confusion, ReportWritesTheMatrixWithSimTruth) {
    const std::string replay = ut_report_test::make_temp_dir("replay_sim");
    const std::string sim = ut_report_test::make_temp_dir("sim");
    const std::string out = ut_report_test::make_temp_dir("out_sim");
    ut_report_test::write_text(replay + "/epochs.csv", tiny_epochs_csv());
    ut_report_test::write_text(replay + "/satellites.csv", kSatellites);
    ut_report_test::write_text(sim + "/sat_truth.csv", kSatTruth);
    ut_report::ReportOptions opt;
    opt.replay_dir = replay;
    opt.sim_dir = sim;
    opt.out_dir = out;
    std::ostringstream log;
    ut_report::run_report(opt, log);
    const std::string csv = ut_report_test::read_text(out + "/confusion.csv");
    EXPECT_EQ(csv,
              "trench_path,truth_los,truth_one,truth_two,truth_multi,truth_diffracted,truth_blocked\n"
              "los,1,0,0,1,0,0\n"
              "one,1,0,1,0,0,0\n"
              "two,0,0,1,0,0,0\n"
              "blocked,0,0,0,0,1,0\n"
              "none,1,0,0,0,0,0\n");
    const std::string md = ut_report_test::read_text(out + "/report.md");
    EXPECT_NE(md.find("| trench los     |   1 |   0 |   0 |     1 |          0 |       0 |     2 |"),
              std::string::npos)
        << md;
    // Truth los column: G01@100 (trench los), G04 (one), G02@101 (none): a third each.
    EXPECT_NE(md.find("| trench los            | 33.3% |   - |  0.0% | 100.0% |"), std::string::npos) << md;
}

TEST(MarkdownTable, PadsEveryColumnToOneWidth) {
    const std::string t =
        ut_report::markdown_table({"a", "value"}, {{"long name", "1"}, {"x", "12345678"}}, {false, true});
    EXPECT_EQ(t,
              "| a         |    value |\n"
              "| --------- | -------: |\n"
              "| long name |        1 |\n"
              "| x         | 12345678 |\n");
}

}  // namespace

TEST(Report, RowsWithImplausibleValuesOrModeNamesAreDroppedAndCounted) {
    const std::string replay = ut_report_test::make_temp_dir("hostile");
    std::string csv = tiny_epochs_csv();
    csv += "2300,1007.000,standard,ok,48.8,2.3,40,8,-5.0,9,,,,7,1,0,0,1,1\n";     // negative HPL
    csv += "2300,1008.000,standard,ok,48.8,2.3,40,8,1e308,9,,,,7,1,0,0,1,1\n";    // HPL 1e308
    csv += "2300,1009.000,-5,ok,48.8,2.3,40,8,5.0,9,,,,7,1,0,0,1,1\n";            // mode "-5"
    csv += "2300,1010.000,standard,ok,48.8,2.3,40,8,5.0,9,,,,7,1,0,0,1e308,1\n";  // error 1e308
    ut_report_test::write_text(replay + "/epochs.csv", csv);
    ut_report::EpochRejects rejects;
    const auto epochs = ut_report::load_epochs(replay + "/epochs.csv", &rejects);
    EXPECT_EQ(epochs.size(), 9u);  // the 9 rows of tiny_epochs_csv()
    EXPECT_EQ(rejects.bad_value, 3);
    EXPECT_EQ(rejects.bad_mode, 1);
    EXPECT_NE(rejects.summary().find("row 11"), std::string::npos) << rejects.summary();

    ut_report::ReportOptions opt;
    opt.replay_dir = replay;
    opt.out_dir = ut_report_test::make_temp_dir("hostile_out") + "/report";
    std::ostringstream log;
    ut_report::run_report(opt, log);
    EXPECT_NE(log.str().find("4 rows dropped"), std::string::npos) << log.str();
    const std::string summary = ut_report_test::read_text(opt.out_dir + "/summary.csv");
    EXPECT_EQ(summary.find("\n-5,"), std::string::npos) << summary;
    EXPECT_EQ(field(summary_row(summary, "standard"), "epochs"), 7);
}

TEST(Report, OutputFolderIsReplacedOnlyWhenItIsAnEarlierReport) {
    const std::string replay = ut_report_test::make_temp_dir("replay_again");
    ut_report_test::write_text(replay + "/epochs.csv", tiny_epochs_csv());
    ut_report::ReportOptions opt;
    opt.replay_dir = replay;
    const std::string parent = ut_report_test::make_temp_dir("reports");
    opt.out_dir = parent + "/r";
    std::ostringstream log;
    ut_report::run_report(opt, log);
    ut_report::run_report(opt, log);  // an earlier report is replaced
    EXPECT_TRUE(ut_report_test::file_exists(opt.out_dir + "/report.md"));
    EXPECT_TRUE(ut_report_test::file_exists(opt.out_dir + "/.urbantrench-output"));
    // A folder of someone's own files is not written into.
    opt.out_dir = parent + "/mine";
    ASSERT_EQ(::mkdir(opt.out_dir.c_str(), 0700), 0);
    ut_report_test::write_text(opt.out_dir + "/thesis.md", "mine");
    EXPECT_THROW(ut_report::run_report(opt, log), std::runtime_error);
    EXPECT_FALSE(ut_report_test::file_exists(opt.out_dir + "/report.md"));
    EXPECT_EQ(ut_report_test::read_text(opt.out_dir + "/thesis.md"), "mine");
}
