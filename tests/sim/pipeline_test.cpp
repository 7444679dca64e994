// utrench-sim end to end on inputs it generates itself (a procedural city and a nominal
// constellation), so these tests need no real data: the RINEX it writes is read back by
// the gnss reader, solved by RTKLIB (skipped when rnx2rtkp is absent) against the
// truth, and the same seed gives byte-identical files.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "core/geodesy.hpp"
#include "ut/gnss/corrections.hpp"
#include "ut/gnss/ephemeris.hpp"
#include "ut/gnss/rinex_nav.hpp"
#include "ut/gnss/rinex_obs.hpp"

namespace {

constexpr double kPi = 3.14159265358979323846;

std::string slurp(const std::string &path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

int run(const std::string &cmd) {
    return std::system((cmd + " > /dev/null 2>&1").c_str());
}

std::vector<std::vector<std::string>> read_csv(const std::string &path) {
    std::vector<std::vector<std::string>> rows;
    std::ifstream in(path);
    std::string line;
    std::getline(in, line);  // header
    while (std::getline(in, line)) {
        std::vector<std::string> f;
        std::stringstream ss(line);
        std::string x;
        while (std::getline(ss, x, ',')) f.push_back(x);
        if (!line.empty() && line.back() == ',') f.push_back("");
        rows.push_back(f);
    }
    return rows;
}

// One generated city and nav file shared by the tests (generation is part of what is tested).
class SimPipeline : public ::testing::Test {
  protected:
    static std::string dir_;
    static void SetUpTestSuite() {
        dir_ = ::testing::TempDir() + "ut_sim_pipeline_" + std::to_string(::getpid());
        ::mkdir(dir_.c_str(), 0777);
        const std::string exe = UT_SIM_EXE;
        ASSERT_EQ(run(exe + " --generate-city " + dir_ + "/city --seed 3 --blocks 4"), 0);
        ASSERT_EQ(run(exe + " --generate-nav " + dir_ + "/nav.rnx --start \"2024-03-12 10:00:00\" --seed 3"),
                  0);
    }
    static std::string sim(const std::string &out, const std::string &extra) {
        const std::string cmd = std::string(UT_SIM_EXE) + " -o " + dir_ + "/" + out + " --city " + dir_ +
                                "/city --nav " + dir_ + "/nav.rnx --start \"2024-03-12 10:00:00\" --quiet " +
                                "--threads 2 " + extra;
        EXPECT_EQ(run(cmd), 0) << cmd;
        return dir_ + "/" + out;
    }
};
std::string SimPipeline::dir_;

TEST_F(SimPipeline, OpenSkyRinexReadsBackConsistentWithOrbitsAndTruth) {
    const std::string out = sim("open", "--no-buildings --duration-s 20 --seed 5");
    ut::gnss::Diagnostics diag;
    const ut::gnss::ObsFile obs = ut::gnss::read_rinex_obs(out + "/obs.rnx", {}, &diag);
    EXPECT_EQ(diag.warning_count, 0u) << diag.summary();
    ASSERT_EQ(obs.epochs.size(), 101u);  // 20 s at 5 Hz, both ends
    const auto truth = read_csv(out + "/truth.csv");
    ASSERT_EQ(truth.size(), obs.epochs.size());
    const auto sat_truth = read_csv(out + "/sat_truth.csv");
    std::map<std::string, double> cn0_truth;
    for (const auto &r : sat_truth)
        if (r[8] == "1") cn0_truth[r[1] + r[2]] = std::stod(r[7]);

    ut::gnss::NavData nav = ut::gnss::read_rinex_nav(dir_ + "/nav.rnx");
    ut::gnss::EphemerisStore store;
    store.add(nav);
    size_t checked = 0;
    for (size_t k = 0; k < obs.epochs.size(); ++k) {
        const auto &e = obs.epochs[k];
        ASSERT_NEAR(e.time.tow_s, std::stod(truth[k][1]), 1e-6);
        EXPECT_GE(e.sats.size(), 10u);  // open sky, GPS + Galileo
        const ut::Geodetic g{std::stod(truth[k][2]) * kPi / 180, std::stod(truth[k][3]) * kPi / 180,
                             std::stod(truth[k][4])};
        const Eigen::Vector3d r = ut::geodetic_to_ecef(g);
        // Residual = P - (range + sat clock + atmosphere): the receiver clock, common to all.
        std::vector<double> res;
        for (const auto &s : e.sats) {
            const auto key = truth[k][1] + s.sat.str();
            ASSERT_TRUE(cn0_truth.count(key)) << key;
            EXPECT_NEAR(s.cn0_dbhz, cn0_truth[key], 1e-3);
            ut::gnss::SatState st;
            double flight = 0;
            ASSERT_EQ(ut::gnss::state_at_transmission(store, s.sat, e.time, s.pseudorange_m, &st, &flight),
                      ut::gnss::EphemerisStatus::Ok);
            const Eigen::Vector3d p = ut::gnss::rotate_to_reception_frame(st.pos_ecef_m, flight);
            const ut::AzEl ae = ut::azimuth_elevation(r, g, p);
            const double atmo = ut::gnss::klobuchar_delay_m(store.klobuchar(), e.time, g.lat_rad, g.lon_rad,
                                                            ae.azimuth_rad, ae.elevation_rad) +
                                ut::gnss::saastamoinen_delay_m(g.lat_rad, g.height_m, ae.elevation_rad);
            res.push_back(s.pseudorange_m + ut::kSpeedOfLight_m_s * (st.clock_bias_s - st.group_delay_s) -
                          (p - r).norm() - atmo);
        }
        double mean = 0;
        for (double x : res) mean += x;
        mean /= static_cast<double>(res.size());
        for (double x : res) {
            EXPECT_LT(std::abs(x - mean), 6.0);  // code noise only (about 1 m at 40+ dB-Hz)
            ++checked;
        }
    }
    EXPECT_GT(checked, 1000u);
}

TEST_F(SimPipeline, RtklibSolvesOpenSkyWithinNoiseOfTruth) {
    if (run("command -v rnx2rtkp") != 0) GTEST_SKIP() << "rnx2rtkp (Debian package rtklib) not installed";
    const std::string out = sim("rtk", "--no-buildings --duration-s 20 --seed 6");
    {
        std::ofstream conf(out + "/spp.conf");
        conf << "pos1-posmode =single\npos1-elmask =5\npos1-ionoopt =brdc\npos1-tropopt =saas\n"
                "pos1-navsys =15\nout-solformat =llh\n";
    }
    ASSERT_EQ(run("rnx2rtkp -k " + out + "/spp.conf -o " + out + "/rtk.pos " + out + "/obs.rnx " + dir_ +
                  "/nav.rnx"),
              0);
    const auto truth = read_csv(out + "/truth.csv");
    std::ifstream in(out + "/rtk.pos");
    std::string line;
    size_t solved = 0, k = 0;
    std::vector<double> herr;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '%') continue;
        std::istringstream ss(line);
        std::string date, time;
        double lat, lon, h;
        ss >> date >> time >> lat >> lon >> h;
        ++solved;
        // Epochs are in order; match on the time of day.
        const double sod = std::stod(time.substr(0, 2)) * 3600 + std::stod(time.substr(3, 2)) * 60 +
                           std::stod(time.substr(6));
        while (k < truth.size() && std::abs(std::fmod(std::stod(truth[k][1]), 86400.0) - sod) > 1e-3) ++k;
        ASSERT_LT(k, truth.size()) << line;
        const double dn = (lat - std::stod(truth[k][2])) * kPi / 180 * 6.37e6;
        const double de = (lon - std::stod(truth[k][3])) * kPi / 180 * 6.37e6 * std::cos(lat * kPi / 180);
        herr.push_back(std::hypot(dn, de));
        EXPECT_LT(std::abs(h - std::stod(truth[k][4])), 10.0);
    }
    EXPECT_GE(solved, 100u);  // every one of the 101 epochs, give or take the first
    std::sort(herr.begin(), herr.end());
    ASSERT_FALSE(herr.empty());
    EXPECT_LT(herr[herr.size() / 2], 2.5);
    EXPECT_LT(herr.back(), 6.0);
}

TEST_F(SimPipeline, SameSeedSameFilesOtherSeedOtherDrive) {
    const std::string a = sim("seed_a", "--duration-s 10 --seed 9");
    const std::string b = sim("seed_b", "--duration-s 10 --seed 9 --threads 1");
    const std::string c = sim("seed_c", "--duration-s 10 --seed 10");
    for (const char *f : {"/obs.rnx", "/truth.csv", "/sat_truth.csv"}) {
        EXPECT_EQ(slurp(a + f), slurp(b + f)) << f;
        EXPECT_FALSE(slurp(a + f).empty()) << f;
    }
    EXPECT_NE(slurp(a + "/truth.csv"), slurp(c + "/truth.csv"));
}

TEST_F(SimPipeline, CityMakesNlosWithPositiveExtraPaths) {
    const std::string out = sim("city", "--duration-s 30 --seed 2");
    const auto rows = read_csv(out + "/sat_truth.csv");
    std::map<std::string, int> paths;
    int tracked_nlos = 0;
    for (const auto &r : rows) {
        ++paths[r[5]];
        if (r[5] == "los") {
            EXPECT_EQ(std::stod(r[6]), 0.0);
        }
        if (r[5] == "one" || r[5] == "two" || r[5] == "multi") {
            EXPECT_GT(std::stod(r[6]), 0.0);
            tracked_nlos += r[8] == "1";
        }
        if (r[5] == "blocked") {
            EXPECT_EQ(r[8], "0");
        }
    }
    EXPECT_GT(paths["los"], 0);
    EXPECT_GT(paths["one"] + paths["two"] + paths["multi"], 0);
    EXPECT_GT(tracked_nlos, 0);
    const std::string summary = slurp(out + "/summary.json");
    EXPECT_NE(summary.find("\"error_distribution\""), std::string::npos);
}

// A recorded trajectory gives the drive its start and its length, unless --duration-s says
// otherwise (the duration was once always the trajectory's). A trajectory drive has its epochs
// at start + k / rate_hz before its end: 20 for the whole of a 21-sample, 20 s record, 10 for
// --duration-s 10.
TEST_F(SimPipeline, TrajectorySetsTheDurationUnlessDurationSIsGiven) {
    const std::string rec = sim("traj_src", "--no-buildings --duration-s 20 --rate-hz 1 --seed 5");
    ASSERT_EQ(read_csv(rec + "/truth.csv").size(), 21u);
    const std::string trajectory = " --trajectory " + rec + "/truth.csv";
    const std::string whole = sim("traj_whole", "--no-buildings --rate-hz 1" + trajectory);
    const std::string part = sim("traj_part", "--no-buildings --rate-hz 1 --duration-s 10" + trajectory);
    EXPECT_EQ(read_csv(whole + "/truth.csv").size(), 20u);
    EXPECT_EQ(read_csv(part + "/truth.csv").size(), 10u);
}

TEST_F(SimPipeline, BadInputsFailWithMessageNotCrash) {
    const std::string exe = UT_SIM_EXE;
    EXPECT_NE(run(exe + " -o " + dir_ + "/bad --city " + dir_ + "/city --nav " + dir_ + "/missing.rnx"), 0);
    EXPECT_NE(run(exe + " -o " + dir_ + "/bad --city " + dir_ + "/nocity --nav " + dir_ + "/nav.rnx"), 0);
    EXPECT_NE(
        run(exe + " -o " + dir_ + "/bad --city " + dir_ + "/city --nav " + dir_ + "/nav.rnx --rate-hz x"), 0);
    EXPECT_NE(run(exe + " --bogus"), 0);
    struct stat sb;
    EXPECT_NE(::stat((dir_ + "/bad/obs.rnx").c_str(), &sb), 0);  // nothing half-written
}

}  // namespace
