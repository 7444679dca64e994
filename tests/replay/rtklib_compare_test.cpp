// utrench-replay's standard mode against RTKLIB's rnx2rtkp single point positioning on
// the same files with matching settings: L1 code, broadcast orbits, Klobuchar (or none),
// Saastamoinen, the same elevation mask and systems, RTKLIB's default variance model
// (replay --weights rtklib) and RAIM off, so that both solve the same equations.
// Epochs are compared where both produced a solution.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <iostream>

#include "replay_test_util.hpp"
#include "ut/gnss/rinex_nav.hpp"
#include "ut/gnss/rinex_obs.hpp"
#include "common/data_dir.hpp"

using namespace ut_test;

namespace {

constexpr double kMaxMedian3dM = 0.5;

struct Comparison {
    std::size_t rtklib_epochs = 0, replay_epochs = 0, common = 0;
    double median_3d_m = NAN, p95_3d_m = NAN, max_3d_m = NAN;
};

int navsys_bits(const std::string &systems) {
    int bits = 0;
    for (char c : systems) {
        if (c == 'G') bits |= 1;
        if (c == 'R') bits |= 4;
        if (c == 'E') bits |= 8;
        if (c == 'J') bits |= 16;
        if (c == 'C') bits |= 32;
    }
    return bits;
}

// Runs both tools; fails the test (and returns false) when either cannot run.
bool compare(const std::string &obs, const std::vector<std::string> &navs, const std::string &systems,
             bool iono, double mask_deg, Comparison *c) {
    const std::string dir = make_temp_dir("rtkcmp");
    if (dir.empty()) {
        ADD_FAILURE() << "cannot make a temp dir";
        return false;
    }
    {
        std::ofstream conf(dir + "/rnx2rtkp.conf");
        conf << "pos1-posmode       =single\n"
                "pos1-frequency     =l1\n"
                "pos1-soltype       =forward\n"
             << "pos1-elmask        =" << mask_deg << "\n"
             << "pos1-snrmask_r     =off\n"
                "pos1-dynamics      =off\n"
                "pos1-tidecorr      =off\n"
             << "pos1-ionoopt       =" << (iono ? "brdc" : "off") << "\n"
             << "pos1-tropopt       =saas\n"
                "pos1-sateph        =brdc\n"
                "pos1-posopt5       =off\n"  // RAIM FDE off: the same satellites on both sides
             << "pos1-navsys        =" << navsys_bits(systems) << "\n"
             << "out-solformat      =xyz\n"
                "out-outhead        =on\n"
                "out-timesys        =gpst\n"
                "out-timeform       =tow\n"
                "out-timendec       =3\n";
    }
    std::string nav_args_rtk, nav_args_replay;
    for (const auto &n : navs) {
        nav_args_rtk += " '" + n + "'";
        nav_args_replay += " --nav '" + n + "'";
    }
    const std::string rtk_cmd = std::string("'") + UT_RNX2RTKP + "' -k '" + dir + "/rnx2rtkp.conf' -o '" +
                                dir + "/rtklib.pos' '" + obs + "'" + nav_args_rtk + " 2>/dev/null";
    if (run_command(rtk_cmd) != 0) {
        ADD_FAILURE() << "rnx2rtkp failed: " << rtk_cmd;
        return false;
    }
    char mask[32];
    std::snprintf(mask, sizeof mask, "%g", mask_deg);
    const std::string replay_cmd = std::string("'") + UT_REPLAY_EXE + "' --obs '" + obs + "'" +
                                   nav_args_replay +
                                   // RAIM off on both sides: no residual test, no exclusion.
                                   " --mode standard --weights rtklib --set integrity_monitoring=0"
                                   " --quiet --no-progress --systems " +
                                   systems + " --elevation-mask-deg " + mask + " -o '" + dir + "/replay'";
    // RTKLIB has no Klobuchar switch per file: without it, give replay no coefficients either.
    if (run_command(replay_cmd + (iono ? "" : " --no-klobuchar")) != 0) {
        ADD_FAILURE() << "utrench-replay failed: " << replay_cmd;
        return false;
    }
    if (iono && read_text(dir + "/replay/summary.json").find("\"klobuchar\": false") != std::string::npos) {
        // RTKLIB would use its built-in coefficients here, replay none: compare without.
        std::cout << "no Klobuchar coefficients in the navigation files: comparing with the ionosphere off\n";
        run_command("rm -rf '" + dir + "'");
        return compare(obs, navs, systems, false, mask_deg, c);
    }
    std::map<long long, std::array<double, 3>> rtk;  // key: tow in ms
    {
        std::ifstream in(dir + "/rtklib.pos");
        std::string line;
        while (std::getline(in, line)) {
            if (line.empty() || line[0] == '%') continue;
            std::istringstream ss(line);
            double week = 0, tow = 0, x = 0, y = 0, z = 0;
            int q = 0;
            if (!(ss >> week >> tow >> x >> y >> z >> q)) continue;
            rtk[std::llround(tow * 1000.0)] = {x, y, z};
        }
    }
    c->rtklib_epochs = rtk.size();
    std::vector<double> d3;
    for (const auto &r : read_csv(dir + "/replay/epochs.csv")) {
        if (r.at("mode") != "standard" || r.at("status") != "ok") continue;
        ++c->replay_epochs;
        // RTKLIB tags its solution with the receiver time corrected by the estimated
        // receiver clock (up to a millisecond here): match the nearest within 10 ms.
        const long long key = std::llround(std::stod(r.at("tow_s")) * 1000.0);
        auto it = rtk.lower_bound(key - 10);
        if (it == rtk.end() || it->first > key + 10) continue;
        double p[3];
        geodetic_to_ecef_test(std::stod(r.at("lat_deg")), std::stod(r.at("lon_deg")),
                              std::stod(r.at("height_m")), p);
        d3.push_back(std::sqrt((p[0] - it->second[0]) * (p[0] - it->second[0]) +
                               (p[1] - it->second[1]) * (p[1] - it->second[1]) +
                               (p[2] - it->second[2]) * (p[2] - it->second[2])));
    }
    c->common = d3.size();
    if (!d3.empty()) {
        std::sort(d3.begin(), d3.end());
        c->median_3d_m = d3[d3.size() / 2];
        c->p95_3d_m = d3[static_cast<std::size_t>(0.95 * static_cast<double>(d3.size() - 1))];
        c->max_3d_m = d3.back();
    }
    run_command("rm -rf '" + dir + "'");
    return true;
}

void report(const char *name, const Comparison &c) {
    std::cout << name << ": rnx2rtkp solved " << c.rtklib_epochs << " epochs, utrench-replay "
              << c.replay_epochs << ", common " << c.common << "; 3D difference median " << c.median_3d_m
              << " m, 95% " << c.p95_3d_m << " m, max " << c.max_3d_m << " m\n";
    ::testing::Test::RecordProperty("rtklib_epochs", static_cast<int>(c.rtklib_epochs));
    ::testing::Test::RecordProperty("replay_epochs", static_cast<int>(c.replay_epochs));
    ::testing::Test::RecordProperty("common_epochs", static_cast<int>(c.common));
    ::testing::Test::RecordProperty("median_3d_m", std::to_string(c.median_3d_m));
}

bool have_rtklib() {
    return std::string(UT_RNX2RTKP).size() > 0 && file_exists(UT_RNX2RTKP);
}

}  // namespace

TEST(RtklibCompare, BerlinRinex2NavGpsGlonassKlobuchar) {
    if (!have_rtklib()) GTEST_SKIP() << "rnx2rtkp not found (Debian package rtklib): comparison skipped";
    const std::string d = berlin_dir();
    if (!file_exists(d + "Berlin_Potsdamer_Platz.obs"))
        GTEST_SKIP() << "Berlin data not found under UT_DATA_DIR";
    Comparison c;
    ASSERT_TRUE(compare(d + "Berlin_Potsdamer_Platz.obs", {d + "brdc1580.16n", d + "brdc1580.16g"}, "GR",
                        true, 10.0, &c));
    report("Berlin .n+.g", c);
    // RTKLIB's chi-square test rejects most epochs of this drive; it still solves some.
    ASSERT_GE(c.common, 10u);
    EXPECT_EQ(c.replay_epochs, 1375u);
    EXPECT_LE(c.median_3d_m, kMaxMedian3dM);
}

TEST(RtklibCompare, BerlinRinex3MixedNavWithoutIonosphere) {
    if (!have_rtklib()) GTEST_SKIP() << "rnx2rtkp not found (Debian package rtklib): comparison skipped";
    const std::string d = berlin_dir();
    if (!file_exists(d + "BRDC00WRD_U_20161580000_01D_MN.rnx")) GTEST_SKIP() << "Berlin data not found";
    Comparison c;
    // The mixed file carries no IONOSPHERIC CORR lines, and RTKLIB would then fall back on
    // built-in coefficients: compare with the ionosphere off on both sides.
    ASSERT_TRUE(compare(d + "Berlin_Potsdamer_Platz.obs", {d + "BRDC00WRD_U_20161580000_01D_MN.rnx"}, "GR",
                        false, 10.0, &c));
    report("Berlin mixed RINEX 3 nav", c);
    ASSERT_GE(c.common, 10u);
    EXPECT_LE(c.median_3d_m, kMaxMedian3dM);
}

// Any other drive: UT_RTKLIB_OBS=file UT_RTKLIB_NAV="nav1;nav2" [UT_RTKLIB_SYSTEMS=GRECJ]
// [UT_RTKLIB_IONO=brdc|off] [UT_RTKLIB_MASK_DEG=10].
TEST(RtklibCompare, DriveFromEnvironment) {
    if (!have_rtklib()) GTEST_SKIP() << "rnx2rtkp not found (Debian package rtklib): comparison skipped";
    const char *obs = std::getenv("UT_RTKLIB_OBS");
    const char *nav = std::getenv("UT_RTKLIB_NAV");
    if (!obs || !nav || !*obs || !*nav)
        GTEST_SKIP() << "set UT_RTKLIB_OBS and UT_RTKLIB_NAV to compare another drive";
    std::vector<std::string> navs;
    std::stringstream ss(nav);
    std::string n;
    while (std::getline(ss, n, ';'))
        if (!n.empty()) navs.push_back(n);
    const char *sys = std::getenv("UT_RTKLIB_SYSTEMS");
    const char *iono = std::getenv("UT_RTKLIB_IONO");
    const char *mask = std::getenv("UT_RTKLIB_MASK_DEG");
    Comparison c;
    ASSERT_TRUE(compare(obs, navs, sys && *sys ? sys : "GRECJ", !(iono && std::string(iono) == "off"),
                        mask && *mask ? std::atof(mask) : 10.0, &c));
    report(obs, c);
    ASSERT_GE(c.common, 1u);
    EXPECT_LE(c.median_3d_m, kMaxMedian3dM);
}

namespace {

// Civil date of a GPS time, written here (not taken from the library under test).
void gps_to_calendar(int week, double tow, int *y, int *mo, int *d, int *h, int *mi, double *s) {
    long long days =
        3657LL + week * 7LL + static_cast<long long>(std::floor(tow / 86400.0));  // from 1970-01-01
    double sod = tow - std::floor(tow / 86400.0) * 86400.0;
    days += 719468;
    const long long era = days / 146097;
    const long long doe = days - era * 146097;
    const long long yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
    const long long doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    const long long mp = (5 * doy + 2) / 153;
    *d = static_cast<int>(doy - (153 * mp + 2) / 5 + 1);
    *mo = static_cast<int>(mp < 10 ? mp + 3 : mp - 9);
    *y = static_cast<int>(yoe + era * 400 + (*mo <= 2));
    *h = static_cast<int>(sod / 3600.0);
    sod -= *h * 3600.0;
    *mi = static_cast<int>(sod / 60.0);
    *s = sod - *mi * 60.0;
}

std::string hdr(const std::string &content, const std::string &label) {
    std::string s = content;
    s.resize(60, ' ');
    return s + label + "\n";
}

std::string value(double v) {
    if (!std::isfinite(v)) return std::string(16, ' ');
    char b[32];
    std::snprintf(b, sizeof b, "%14.3f  ", v);
    return b;
}

}  // namespace

// The Berlin drive transcribed to RINEX 3.03 (GPS and GLONASS, C1C L1C S1C D1C): the
// RINEX 3 reader must give back the same observations, and RTKLIB must agree with
// replay on the RINEX 3 file as on the RINEX 2 one.
TEST(RtklibCompare, BerlinTranscribedToRinex3) {
    const std::string d = berlin_dir();
    if (!file_exists(d + "Berlin_Potsdamer_Platz.obs"))
        GTEST_SKIP() << "Berlin data not found under UT_DATA_DIR";
    const ut::gnss::ObsFile v2 = ut::gnss::read_rinex_obs(d + "Berlin_Potsdamer_Platz.obs");
    const std::string dir = make_temp_dir("rnx3");
    const std::string path = dir + "/berlin303.rnx";
    {
        std::ofstream out(path);
        out << hdr("     3.03           OBSERVATION DATA    M", "RINEX VERSION / TYPE");
        out << hdr("G    4 C1C L1C S1C D1C", "SYS / # / OBS TYPES");
        out << hdr("R    4 C1C L1C S1C D1C", "SYS / # / OBS TYPES");
        out << hdr("  2016     6     6    11    10   41.7000000     GPS", "TIME OF FIRST OBS");
        out << hdr("", "END OF HEADER");
        for (const auto &e : v2.epochs) {
            int y, mo, da, h, mi;
            double s;
            gps_to_calendar(e.time.week, e.time.tow_s, &y, &mo, &da, &h, &mi, &s);
            std::vector<const ut::gnss::SatObservation *> keep;
            for (const auto &o : e.sats)
                if (o.sat.system == ut::gnss::System::Gps || o.sat.system == ut::gnss::System::Glonass)
                    keep.push_back(&o);
            char line[80];
            std::snprintf(line, sizeof line, "> %4d %02d %02d %02d %02d%11.7f  0%3zu", y, mo, da, h, mi, s,
                          keep.size());
            out << line << "\n";
            for (const auto *o : keep)
                out << o->sat.str() << value(o->pseudorange_m) << value(o->carrier_phase_cycles)
                    << value(o->cn0_dbhz) << value(o->doppler_hz) << "\n";
        }
    }
    ut::gnss::Diagnostics diag;
    const ut::gnss::ObsFile v3 = ut::gnss::read_rinex_obs(path, {}, &diag);
    EXPECT_EQ(diag.warning_count, 0u) << diag.summary();
    ASSERT_EQ(v3.epochs.size(), v2.epochs.size());
    std::size_t compared = 0;
    for (std::size_t i = 0; i < v2.epochs.size(); ++i) {
        EXPECT_NEAR(v3.epochs[i].time - v2.epochs[i].time, 0.0, 1e-6);
        std::size_t k = 0;
        for (const auto &o : v2.epochs[i].sats) {
            if (o.sat.system != ut::gnss::System::Gps && o.sat.system != ut::gnss::System::Glonass) continue;
            ASSERT_LT(k, v3.epochs[i].sats.size());
            const auto &p = v3.epochs[i].sats[k++];
            EXPECT_EQ(p.sat, o.sat);
            EXPECT_NEAR(p.pseudorange_m, o.pseudorange_m, 1e-3);
            EXPECT_NEAR(p.cn0_dbhz, o.cn0_dbhz, 1e-3);
            ++compared;
        }
    }
    EXPECT_GT(compared, 15000u);
    if (have_rtklib()) {
        Comparison c;
        ASSERT_TRUE(compare(path, {d + "brdc1580.16n", d + "brdc1580.16g"}, "GR", true, 10.0, &c));
        report("Berlin as RINEX 3.03", c);
        ASSERT_GE(c.common, 10u);
        EXPECT_LE(c.median_3d_m, kMaxMedian3dM);
    }
    run_command("rm -rf '" + dir + "'");
}

#ifdef UT_SIM_EXE
// A RINEX 3.03 multi-GNSS file (GPS, GLONASS, Galileo, BeiDou incl. a GEO) from the
// simulator in open sky at Hong Kong, on the real 2016 broadcast ephemerides: RTKLIB
// computes every orbit and clock with its own code, so agreement checks ours.
TEST(RtklibCompare, SimulatedMultiGnssRinex3AtHongKong) {
    if (!have_rtklib()) GTEST_SKIP() << "rnx2rtkp not found (Debian package rtklib): comparison skipped";
    const std::string d = berlin_dir();
    if (!file_exists(d + "BRDC00WRD_U_20161580000_01D_MN.rnx")) GTEST_SKIP() << "Berlin data not found";
    const std::string dir = make_temp_dir("simcmp");
    const std::string sim = std::string("'") + UT_SIM_EXE + "'";
    const std::string nav =
        " --nav '" + d + "BRDC00WRD_U_20161580000_01D_MN.rnx' --nav '" + d + "brdc1580.16n'";
    if (run_command(sim + " --generate-city '" + dir +
                    "/city' --seed 3 --blocks 3 --origin 22.30,114.17 --quiet > '" + dir +
                    "/sim.log' 2>&1") != 0 ||
        run_command(sim + " -o '" + dir + "/sim' --city '" + dir + "/city' --no-buildings" + nav +
                    " --start '2016-06-06 11:10:00' --duration-s 60 --rate-hz 1 --systems GREC --threads 1 "
                    "--quiet >> '" +
                    dir + "/sim.log' 2>&1") != 0) {
        const std::string log = read_text(dir + "/sim.log");
        run_command("rm -rf '" + dir + "'");
        FAIL() << "utrench-sim did not run: " << log;
    }
    const std::string obs = read_text(dir + "/sim/obs.rnx");
    EXPECT_NE(obs.find("\nE"), std::string::npos);
    EXPECT_NE(obs.find("\nC0"), std::string::npos);  // a BeiDou GEO
    Comparison c;
    ASSERT_TRUE(compare(dir + "/sim/obs.rnx", {d + "BRDC00WRD_U_20161580000_01D_MN.rnx", d + "brdc1580.16n"},
                        "GREC", true, 10.0, &c));
    report("simulated Hong Kong GREC RINEX 3", c);
    EXPECT_GE(c.common, 50u);
    EXPECT_LE(c.median_3d_m, kMaxMedian3dM);
    run_command("rm -rf '" + dir + "'");
}
#endif

namespace {

std::string corpus_file(const std::string &name) {
    return ut_test::data_dir() + "/rinex-corpus/" + name;
}

// What RTKLIB read, from its level-4 trace: the satellite number of each navigation
// record it decoded ("decode_eph" GPS, "decode_geph" GLONASS, sat = 32 + slot) and the
// time of each observation epoch.
struct RtklibRecords {
    std::vector<int> eph_sats, geph_sats;
    std::vector<std::string> epoch_times;
};

bool rtklib_records(const std::string &obs, const std::string &nav, RtklibRecords *out) {
    const std::string dir = make_temp_dir("rtktrace");
    const std::string cmd = std::string("'") + UT_RNX2RTKP + "' -x 4 -o '" + dir + "/o.pos' '" + obs + "' '" + nav +
                            "' > /dev/null 2>&1";
    run_command(cmd);
    std::ifstream in(dir + "/o.pos.trace");
    if (!in) return false;
    std::string line;
    while (std::getline(in, line)) {
        const auto sat_of = [&](const char *tag) {
            const auto p = line.find("sat=");
            return line.find(tag) != std::string::npos && p != std::string::npos ? std::atoi(line.c_str() + p + 4)
                                                                                  : -1;
        };
        if (int s = sat_of("decode_eph:"); s > 0) out->eph_sats.push_back(s);
        if (int s = sat_of("decode_geph:"); s > 0) out->geph_sats.push_back(s);
        const auto t = line.find("decode_obsepoch: time=");
        if (t != std::string::npos && line.find("flag=0") != std::string::npos)
            out->epoch_times.push_back(line.substr(t + 22, 23));
    }
    run_command("rm -rf '" + dir + "'");
    return true;
}

}  // namespace

// On RTKLIB's own test files the readers keep exactly the records RTKLIB decodes, in the
// same order, and the standard solution on the clean 2005 pair is RTKLIB's to the millimetre.
TEST(RtklibCompare, RinexCorpusRecordForRecordAndPositionToTheMillimetre) {
    if (!have_rtklib()) GTEST_SKIP() << "rnx2rtkp not found (Debian package rtklib): comparison skipped";
    const std::string obs = corpus_file("07590920.05o");
    if (!file_exists(obs)) GTEST_SKIP() << "rinex corpus not found under UT_DATA_DIR";
    for (const char *name : {"07590920.05n", "brdc3050.12n", "brdc3050.12g", "brdc0910.09g"}) {
        RtklibRecords rtk;
        ASSERT_TRUE(rtklib_records(obs, corpus_file(name), &rtk)) << name;
        ut::gnss::Diagnostics diag;
        const ut::gnss::NavData nav = ut::gnss::read_rinex_nav(corpus_file(name), &diag);
        std::vector<int> eph, geph;
        for (const auto &e : nav.kepler) eph.push_back(e.sat.prn);
        for (const auto &g : nav.glonass) geph.push_back(32 + g.sat.prn);
        EXPECT_EQ(eph, rtk.eph_sats) << name << "\n" << diag.summary();
        EXPECT_EQ(geph, rtk.geph_sats) << name << "\n" << diag.summary();
        EXPECT_GT(eph.size() + geph.size(), 100u) << name;
    }
    RtklibRecords rtk;
    ASSERT_TRUE(rtklib_records(obs, corpus_file("07590920.05n"), &rtk));
    const ut::gnss::ObsFile o = ut::gnss::read_rinex_obs(obs);
    ASSERT_EQ(o.epochs.size(), rtk.epoch_times.size());
    for (std::size_t i = 0; i < o.epochs.size(); ++i) {
        int y, mo, da, h, mi;
        double s;
        gps_to_calendar(o.epochs[i].time.week, o.epochs[i].time.tow_s, &y, &mo, &da, &h, &mi, &s);
        char t[32];
        std::snprintf(t, sizeof t, "%04d/%02d/%02d %02d:%02d:%06.3f", y, mo, da, h, mi, s);
        EXPECT_EQ(t, rtk.epoch_times[i]) << "epoch " << i;
    }
    Comparison c;
    ASSERT_TRUE(compare(obs, {corpus_file("07590920.05n")}, "G", true, 10.0, &c));
    report("RTKLIB 07590920.05o/.05n", c);
    EXPECT_EQ(c.common, 120u);
    // Measured: median 0.5 mm, max 2.0 mm; epochs.csv carries heights to the millimetre
    // and rnx2rtkp's xyz to 0.1 mm, so the millimetre is what the files can show.
    EXPECT_LE(c.median_3d_m, 0.001);
    EXPECT_LE(c.max_3d_m, 0.003);
}
