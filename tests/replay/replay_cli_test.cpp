// utrench-replay end to end on the Berlin drive: output files and their contract,
// errors against the ground truth recomputed here, the no-map message, bad input.
#include <gtest/gtest.h>

#include <dirent.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <map>
#include <cstdio>
#include <iostream>

#include "replay_test_util.hpp"

using namespace ut_test;

namespace {

std::string replay() {
    return std::string("'") + UT_REPLAY_EXE + "'";
}

std::vector<std::string> list_dir(const std::string &dir) {
    std::vector<std::string> names;
    if (DIR *d = opendir(dir.c_str())) {
        while (dirent *e = readdir(d)) {
            const std::string n = e->d_name;
            if (n != "." && n != "..") names.push_back(n);
        }
        closedir(d);
    }
    std::sort(names.begin(), names.end());
    return names;
}

class BerlinReplay : public ::testing::Test {
  protected:
    static void SetUpTestSuite() {
        const std::string d = berlin_dir();
        if (!file_exists(d + "Berlin_Potsdamer_Platz.obs")) return;
        out_ = make_temp_dir("replay");
        const std::string cmd = replay() + " --obs '" + d + "Berlin_Potsdamer_Platz.obs' --nav '" + d +
                                "brdc1580.16n' --nav '" + d + "brdc1580.16g' --truth '" + d +
                                "Berlin_Potsdamer_Platz_GT.txt' --mode all --no-progress -o '" + out_ +
                                "' > '" + out_ + ".stdout' 2> '" + out_ + ".stderr'";
        rc_ = run_command(cmd);
    }
    static void TearDownTestSuite() {
        if (!out_.empty()) run_command("rm -rf '" + out_ + "' '" + out_ + ".stdout' '" + out_ + ".stderr'");
    }
    void SetUp() override {
        if (out_.empty()) GTEST_SKIP() << "Berlin data not found under UT_DATA_DIR";
    }
    static std::string out_;
    static int rc_;
};
std::string BerlinReplay::out_;
int BerlinReplay::rc_ = -1;

}  // namespace

TEST_F(BerlinReplay, WritesEveryOutputAndNoTemporaryFile) {
    ASSERT_EQ(rc_, 0) << read_text(out_ + ".stderr");
    const std::vector<std::string> expected = {".urbantrench-output",
                                               "epochs.csv",
                                               "satellites.csv",
                                               "summary.csv",
                                               "summary.json",
                                               "track_corrected.geojson",
                                               "track_los-only.geojson",
                                               "track_probabilistic.geojson",
                                               "track_standard.geojson",
                                               "tracks.kml"};
    std::vector<std::string> sorted = expected;
    std::sort(sorted.begin(), sorted.end());
    EXPECT_EQ(list_dir(out_), sorted);
}

TEST_F(BerlinReplay, WithoutMapOnlyStandardRunsAndTheOthersSaySo) {
    ASSERT_EQ(rc_, 0);
    EXPECT_NE(read_text(out_ + ".stderr").find("no --map given"), std::string::npos);
    std::map<std::string, std::map<std::string, int>> status_count;
    const auto rows = read_csv(out_ + "/epochs.csv");
    for (const auto &r : rows) ++status_count[r.at("mode")][r.at("status")];
    EXPECT_EQ(status_count["los-only"]["no_map"], 1375);
    EXPECT_EQ(status_count["corrected"]["no_map"], 1375);
    EXPECT_EQ(status_count["probabilistic"]["no_map"], 1375);
    // Standard solves every epoch; its integrity monitor may refuse a few of them (a residual
    // test that exclusions cannot mend, or nothing left to test with), which it says.
    std::map<std::string, int> &standard = status_count["standard"];
    EXPECT_EQ(standard["ok"] + standard["integrity_failed"] + standard["integrity_unavailable"], 1375);
    EXPECT_GT(standard["ok"], 1300);
    for (const auto &r : rows)
        for (const auto &kv : r) EXPECT_EQ(kv.second.find("nan"), std::string::npos) << kv.first;
}

TEST_F(BerlinReplay, ErrorsMatchTheGroundTruthRecomputedHere) {
    ASSERT_EQ(rc_, 0);
    // The smartLoc truth: "point3 t x y z", t from the first epoch (TOW 126641.7).
    std::map<long long, std::array<double, 3>> truth;
    {
        std::ifstream in(berlin_dir() + "Berlin_Potsdamer_Platz_GT.txt");
        std::string tag;
        double t, x, y, z;
        std::string rest;
        while (in >> tag >> t >> x >> y >> z) {
            std::getline(in, rest);
            truth[std::llround((126641.7 + t) * 10.0)] = {x, y, z};
        }
    }
    ASSERT_GT(truth.size(), 1000u);
    std::vector<double> h;
    int checked = 0, solved = 0;
    for (const auto &r : read_csv(out_ + "/epochs.csv")) {
        if (r.at("mode") != "standard" || r.at("status") != "ok") continue;
        ++solved;
        const auto it = truth.find(std::llround(std::stod(r.at("tow_s")) * 10.0));
        if (it == truth.end() || r.at("err_3d_m").empty()) continue;
        double p[3];
        geodetic_to_ecef_test(std::stod(r.at("lat_deg")), std::stod(r.at("lon_deg")),
                              std::stod(r.at("height_m")), p);
        const double d3 = std::sqrt((p[0] - it->second[0]) * (p[0] - it->second[0]) +
                                    (p[1] - it->second[1]) * (p[1] - it->second[1]) +
                                    (p[2] - it->second[2]) * (p[2] - it->second[2]));
        EXPECT_NEAR(std::stod(r.at("err_3d_m")), d3, 0.01);
        h.push_back(std::stod(r.at("err_h_m")));
        ++checked;
    }
    EXPECT_GT(checked, 1300);
    std::sort(h.begin(), h.end());
    const double median = h[h.size() / 2];
    std::cout << "Berlin standard mode: " << checked << " epochs against truth, horizontal median " << median
              << " m, 95% " << h[static_cast<std::size_t>(0.95 * static_cast<double>(h.size() - 1))]
              << " m\n";
    // The summary reports the same distribution.
    const auto summary = read_csv(out_ + "/summary.csv");
    bool found = false;
    for (const auto &r : summary) {
        if (r.at("mode") != "standard") continue;
        found = true;
        EXPECT_NEAR(std::stod(r.at("h50_m")), median, 0.5);
        EXPECT_EQ(r.at("epochs"), "1375");
        char availability[16];
        std::snprintf(availability, sizeof availability, "%.4f", solved / 1375.0);
        EXPECT_EQ(r.at("availability"), availability);
    }
    EXPECT_TRUE(found);
}

// The receiver's Doppler gives the solver a velocity (ut_result.velocity_enu_mps, the epochs'
// vel_* columns); against the ground truth differenced over 0.6 s around each epoch.
TEST_F(BerlinReplay, DopplerVelocityAgreesWithTheGroundTruth) {
    ASSERT_EQ(rc_, 0);
    std::map<long long, std::array<double, 3>> truth;
    {
        std::ifstream in(berlin_dir() + "Berlin_Potsdamer_Platz_GT.txt");
        std::string tag, rest;
        double t, x, y, z;
        while (in >> tag >> t >> x >> y >> z) {
            std::getline(in, rest);
            truth[std::llround((126641.7 + t) * 10.0)] = {x, y, z};
        }
    }
    std::vector<double> err;
    for (const auto &r : read_csv(out_ + "/epochs.csv")) {
        if (r.at("mode") != "standard" || r.at("vel_e_mps").empty()) continue;
        const long long k = std::llround(std::stod(r.at("tow_s")) * 10.0);
        const auto a = truth.find(k - 4), b = truth.find(k + 2);
        if (a == truth.end() || b == truth.end()) continue;
        const double lat = std::stod(r.at("lat_deg")) * M_PI / 180.0, lon = std::stod(r.at("lon_deg")) * M_PI / 180.0;
        double d[3];
        for (int i = 0; i < 3; ++i) d[i] = (b->second[i] - a->second[i]) / 0.6;
        const double ve = -std::sin(lon) * d[0] + std::cos(lon) * d[1];
        const double vn = -std::sin(lat) * std::cos(lon) * d[0] - std::sin(lat) * std::sin(lon) * d[1] + std::cos(lat) * d[2];
        err.push_back(std::hypot(std::stod(r.at("vel_e_mps")) - ve, std::stod(r.at("vel_n_mps")) - vn));
        EXPECT_GT(std::stod(r.at("vel_sigma_h_mps")), 0.0);
    }
    ASSERT_GT(err.size(), 1000u);  // epochs with truth samples 0.4 s before and 0.2 s after
    std::sort(err.begin(), err.end());
    const double median = err[err.size() / 2];
    std::cout << "Berlin Doppler velocity against the truth: median " << median << " m/s over " << err.size()
              << " epochs\n";
    EXPECT_LT(median, 1.0);  // a fix-difference velocity at 5 Hz errs by metres per second
}

TEST_F(BerlinReplay, SatelliteRowsFollowTheContract) {
    ASSERT_EQ(rc_, 0);
    const auto rows = read_csv(out_ + "/satellites.csv");
    ASSERT_GT(rows.size(), 10000u);
    int used = 0;
    for (const auto &r : rows) {
        ASSERT_EQ(r.at("sat").size(), 3u);
        EXPECT_TRUE(r.at("sat")[0] == 'G' || r.at("sat")[0] == 'R') << r.at("sat");
        EXPECT_EQ(r.at("trench_path"), "none");  // no map
        used += r.at("used_standard") == "1";
        if (!r.at("el_deg").empty()) {
            const double el = std::stod(r.at("el_deg"));
            EXPECT_GE(el, -90.0);
            EXPECT_LE(el, 90.0);
        }
    }
    EXPECT_GT(used, 10000);
}

TEST(ReplayCli, BadCommandLinesAndMissingFiles) {
    EXPECT_EQ(run_command(replay() + " --bogus > /dev/null 2>&1"), 64);
    EXPECT_EQ(run_command(replay() + " --obs x --nav y > /dev/null 2>&1"), 64);  // no -o
    EXPECT_EQ(run_command(replay() + " --help > /dev/null 2>&1"), 0);
    EXPECT_EQ(run_command(replay() + " --obs x --nav y --rough-fix sideways -o z > /dev/null 2>&1"), 64);
    const std::string dir = make_temp_dir("replaycli");
    EXPECT_EQ(run_command(replay() + " --obs /nonexistent.obs --nav /nonexistent.nav -o '" + dir +
                          "/o' 2> '" + dir + "/err'"),
              1);
    EXPECT_NE(read_text(dir + "/err").find("cannot open"), std::string::npos);
    run_command("rm -rf '" + dir + "'");
}

TEST(ReplayCli, BrokenObservationFileIsReplayedWithCountedWarnings) {
    const std::string d = berlin_dir();
    if (!file_exists(d + "Berlin_Potsdamer_Platz.obs"))
        GTEST_SKIP() << "Berlin data not found under UT_DATA_DIR";
    const std::string dir = make_temp_dir("replaybad");
    // Damage a copy: a truncated observation line, letters in a number column, an unknown
    // system in a satellite list, an epoch that announces more satellites than it has.
    std::ifstream in(d + "Berlin_Potsdamer_Platz.obs");
    std::ofstream out(dir + "/broken.obs");
    std::string line;
    int n = 0, damaged = 0;
    while (std::getline(in, line)) {
        ++n;
        if (n == 40) line = line.substr(0, 20);                          // truncated
        if (n == 200 && line.size() > 10) line.replace(4, 6, "x1y2z3");  // wrong column
        if (n > 300 && damaged == 0 && line.size() > 40 && line[0] == ' ' && line[28] == '0' &&
            line.find('G', 32) != std::string::npos) {
            line[line.find('G', 32)] = 'Q';  // unknown system letter
            damaged = 1;
        }
        out << line << "\n";
        if (n == 5000) break;  // and the file ends in the middle of an epoch
    }
    out.close();
    const int rc = run_command(
        replay() + " --obs '" + dir + "/broken.obs' --nav '" + d + "brdc1580.16n' --nav '" + d +
        "brdc1580.16g' --mode standard --no-progress -o '" + dir + "/o' > /dev/null 2> '" + dir + "/err'");
    const std::string err = read_text(dir + "/err");
    EXPECT_EQ(rc, 0) << err;
    EXPECT_NE(err.find("warnings in"), std::string::npos) << err;
    EXPECT_NE(err.find("broken.obs:40"), std::string::npos) << err;
    const std::string summary = read_text(dir + "/o/summary.json");
    EXPECT_EQ(summary.find("\"obs\": 0,"), std::string::npos) << summary;
    EXPECT_GT(read_csv(dir + "/o/epochs.csv").size(), 200u);
    run_command("rm -rf '" + dir + "'");
}
