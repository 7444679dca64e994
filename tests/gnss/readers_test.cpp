// RINEX observation/navigation and truth readers on files written in the test, and
// on deliberately broken ones: every problem is a counted warning with its line.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <utility>

#include "gnss/rinex_writer.hpp"
#include "ut/gnss/rinex_nav.hpp"
#include "ut/gnss/rinex_obs.hpp"
#include "ut/gnss/truth.hpp"
#include "common/data_dir.hpp"

using namespace ut::gnss;
using ut_test::d19;
using ut_test::header_line;
using ut_test::obs_values;

namespace {

constexpr double kTolM = 1e-3;

std::string berlin_like_v2() {
    std::string f = ut_test::v2_obs_header({"C1", "L1", "S1", "D1", "P1"});
    f += ut_test::v2_epoch(16, 6, 6, 11, 10, 41.7, 0, {"G12", "R20", "S20"});
    f += obs_values({19834589.652, 104231461.634, 49.0, 221.941, 19834590.5}, 5);
    f += obs_values({19784632.158, 105797330.978, 40.0, 2212.847, std::nullopt}, 5);
    f += obs_values({39064556.539, 205285625.594, 41.0, 297.699, std::nullopt}, 5);
    f += ut_test::v2_epoch(16, 6, 6, 11, 10, 42.0, 0, {"G12", "  5"});
    f += obs_values({std::nullopt, 104231395.100, 49.0, 221.521, 19834577.0}, 5);  // no C1: P1 is used
    f += obs_values({21000000.0, std::nullopt, std::nullopt, std::nullopt, std::nullopt}, 5);
    return f;
}

}  // namespace

TEST(RinexObsV2, ReadsValuesTimesAndCodes) {
    Diagnostics d;
    const ObsFile f = parse_rinex_obs_text(berlin_like_v2(), {}, &d);
    EXPECT_EQ(d.warning_count, 0u) << d.summary();
    ASSERT_EQ(f.epochs.size(), 2u);
    const ObsEpoch &e0 = f.epochs[0];
    // 2016-06-06 is Monday of GPS week 1900: 86400 + 11 h 10 min 41.7 s.
    EXPECT_EQ(e0.time.week, 1900);
    EXPECT_NEAR(e0.time.tow_s, 86400.0 + 11 * 3600 + 10 * 60 + 41.7, 1e-6);
    ASSERT_EQ(e0.sats.size(), 3u);
    // Sorted by system letter then PRN: C < E < G < R < S in the enum's char order.
    EXPECT_EQ(e0.sats[0].sat.str(), "G12");
    EXPECT_NEAR(e0.sats[0].pseudorange_m, 19834589.652, kTolM);
    EXPECT_STREQ(e0.sats[0].code.data(), "C1C");
    EXPECT_NEAR(e0.sats[0].cn0_dbhz, 49.0, 1e-9);
    EXPECT_NEAR(e0.sats[0].doppler_hz, 221.941, 1e-9);
    EXPECT_NEAR(e0.sats[0].carrier_phase_cycles, 104231461.634, kTolM);
    EXPECT_EQ(e0.sats[1].sat.str(), "R20");
    EXPECT_EQ(e0.sats[2].sat.str(), "S20");
    const ObsEpoch &e1 = f.epochs[1];
    ASSERT_EQ(e1.sats.size(), 2u);
    EXPECT_EQ(e1.sats[0].sat.str(), "G05");  // blank system letter = GPS in RINEX 2
    EXPECT_EQ(e1.sats[1].sat.str(), "G12");
    EXPECT_STREQ(e1.sats[1].code.data(), "C1W");  // P1 of GPS
    EXPECT_NEAR(e1.sats[1].pseudorange_m, 19834577.0, kTolM);
    EXPECT_TRUE(std::isnan(e1.sats[0].cn0_dbhz));
}

TEST(RinexObsV2, PriorityIsConfigurable) {
    ObsReadOptions o;
    o.priority.pseudorange_codes[System::Gps] = {"C1W", "C1C"};
    const ObsFile f = parse_rinex_obs_text(berlin_like_v2(), o, nullptr);
    ASSERT_FALSE(f.epochs.empty());
    EXPECT_STREQ(f.epochs[0].sats[0].code.data(), "C1W");
    EXPECT_NEAR(f.epochs[0].sats[0].pseudorange_m, 19834590.5, kTolM);
}

TEST(RinexObsV2, MoreThanTwelveSatellitesAndContinuationLines) {
    std::vector<std::string> sats;
    std::string body;
    for (int i = 1; i <= 14; ++i) {
        char b[8];
        std::snprintf(b, sizeof b, "G%02d", i);
        sats.push_back(b);
    }
    std::vector<std::string> types = {"C1", "L1", "S1", "D1", "C2", "P2"};  // 6 types: 2 lines per satellite
    std::string f = ut_test::v2_obs_header(types, 'G');
    f += ut_test::v2_epoch(16, 6, 6, 11, 10, 41.7, 0, sats);
    for (int i = 1; i <= 14; ++i)
        f += obs_values({2.0e7 + i, 1.0e8, 45.0, 100.0, 2.0e7 + i + 5, 2.0e7 + i + 6}, 5);
    Diagnostics d;
    const ObsFile o = parse_rinex_obs_text(f, {}, &d);
    EXPECT_EQ(d.warning_count, 0u) << d.summary();
    ASSERT_EQ(o.epochs.size(), 1u);
    ASSERT_EQ(o.epochs[0].sats.size(), 14u);
    EXPECT_NEAR(o.epochs[0].sats[13].pseudorange_m, 2.0e7 + 14, kTolM);
}

TEST(RinexObsV2, EventEpochsAreSkippedAndPowerFailureKept) {
    std::string f = ut_test::v2_obs_header({"C1", "S1"});
    f += ut_test::v2_epoch(16, 6, 6, 11, 10, 41.0, 1, {"G01"});  // power failure before: data valid
    f += obs_values({2.1e7, 40.0}, 5);
    f += ut_test::v2_epoch(16, 6, 6, 11, 10, 42.0, 4, {"", ""});  // 2 header records follow
    f += header_line("an inserted comment", "COMMENT");
    f += header_line("another one", "COMMENT");
    f += ut_test::v2_epoch(16, 6, 6, 11, 10, 43.0, 0, {"G01"});
    f += obs_values({2.1e7 + 10, 40.0}, 5);
    Diagnostics d;
    const ObsFile o = parse_rinex_obs_text(f, {}, &d);
    EXPECT_EQ(d.warning_count, 0u) << d.summary();
    ASSERT_EQ(o.epochs.size(), 2u);
    EXPECT_EQ(o.epochs[0].flag, 1);
    EXPECT_NEAR(o.epochs[1].sats[0].pseudorange_m, 2.1e7 + 10, kTolM);
}

TEST(RinexObsV2, BrokenFileGivesCountedWarningsWithLineNumbers) {
    std::string f = ut_test::v2_obs_header({"C1", "S1"});                      // 4 header lines
    f += ut_test::v2_epoch(16, 6, 6, 11, 10, 41.0, 0, {"G01", "X02", "G03"});  // line 5: unknown system X
    f += obs_values({2.1e7, 40.0}, 5);                                         // 6
    f += obs_values({2.2e7, 41.0}, 5);                                         // 7 (X02, skipped)
    f += "  2.3e7 garbage in the column\n";                                    // 8 wrong column
    f += ut_test::v2_epoch(16, 6, 6, 11, 10, 42.0, 0, {"G01", "G02", "G03"});  // 9: header lie (3, only 1)
    f += obs_values({2.1e7 + 1, 40.0}, 5);                                     // 10
    f += ut_test::v2_epoch(16, 6, 6, 11, 10, 43.0, 0, {"G01"});                // 11
    f += "  2100000";                                                          // 12 truncated last line
    Diagnostics d;
    const ObsFile o = parse_rinex_obs_text(f, {}, &d);
    ASSERT_GE(d.warning_count, 3u) << d.summary();
    auto has = [&](std::size_t line, const char *word) {
        for (const auto &w : d.warnings)
            if (w.line == line && w.message.find(word) != std::string::npos) return true;
        return false;
    };
    EXPECT_TRUE(has(5, "unknown satellite system")) << d.summary();
    EXPECT_TRUE(has(8, "malformed")) << d.summary();
    EXPECT_TRUE(has(11, "fewer satellites")) << d.summary();
    EXPECT_TRUE(has(12, "malformed")) << d.summary();
    // What survived: epoch 1 with G01 only, epoch 2 with G01, epoch 3 without its cut value.
    ASSERT_EQ(o.epochs.size(), 3u);
    ASSERT_EQ(o.epochs[0].sats.size(), 1u);
    EXPECT_EQ(o.epochs[0].sats[0].sat.str(), "G01");
    ASSERT_EQ(o.epochs[1].sats.size(), 1u);
    EXPECT_EQ(o.epochs[2].sats.size(), 0u);
}

TEST(RinexObs, NotRinexIsAnError) {
    EXPECT_THROW(parse_rinex_obs_text("hello\n"), std::runtime_error);
    EXPECT_THROW(parse_rinex_obs_text(""), std::runtime_error);
    // A navigation file handed as observations.
    EXPECT_THROW(
        parse_rinex_obs_text(header_line("     2              NAVIGATION DATA", "RINEX VERSION / TYPE")),
        std::runtime_error);
}

namespace {

std::string v3_file() {
    std::string f = header_line("     3.03           OBSERVATION DATA    M", "RINEX VERSION / TYPE");
    f += header_line("G    4 C1C L1C D1C S1C", "SYS / # / OBS TYPES");
    f += header_line("R    2 C1C S1C", "SYS / # / OBS TYPES");
    f += header_line("E    3 C1X C5X S1X", "SYS / # / OBS TYPES");
    f += header_line("C    2 C2I S2I", "SYS / # / OBS TYPES");
    f += header_line("  2 R01  1 R02 -4", "GLONASS SLOT / FRQ #");
    f += header_line("  2018     3     1     0     0    0.0000000     GPS", "TIME OF FIRST OBS");
    f += header_line("", "END OF HEADER");
    f += ut_test::v3_epoch(2018, 3, 1, 0, 0, 0.0, 0, 5);
    f += obs_values({22000000.125, 115000000.5, -1200.25, 44.0}, 0, "G07");
    f += obs_values({21000000.0, 38.0}, 0, "R02");
    f += obs_values({23000000.0, 23000001.0, 40.0}, 0, "E11");
    f += obs_values({24000000.0, 35.0}, 0, "C03");
    f += obs_values({25000000.0, 30.0}, 0, "J01");  // QZSS not declared in the header
    f += ut_test::v3_epoch(2018, 3, 1, 0, 0, 1.0, 0, 3);
    f += obs_values({22000100.0, std::nullopt, std::nullopt, 44.0}, 0, "G07");
    f += "Y05  1234.5\n";                                 // unknown system
    f += ut_test::v3_epoch(2018, 3, 1, 0, 0, 2.0, 0, 1);  // the previous epoch was one satellite short
    f += obs_values({22000200.0, std::nullopt, std::nullopt, 44.0}, 0, "G07");
    return f;
}

}  // namespace

TEST(RinexObsV3, MultiGnssCodesAndGlonassChannels) {
    Diagnostics d;
    const ObsFile o = parse_rinex_obs_text(v3_file(), {}, &d);
    ASSERT_EQ(o.epochs.size(), 3u) << d.summary();
    const ObsEpoch &e = o.epochs[0];
    ASSERT_EQ(e.sats.size(), 4u) << d.summary();
    // 2018-03-01 is a Thursday of GPS week 1990.
    EXPECT_EQ(e.time.week, 1990);
    EXPECT_NEAR(e.time.tow_s, 4 * 86400.0, 1e-9);
    std::map<std::string, const SatObservation *> by;
    for (const auto &s : e.sats) by[s.sat.str()] = &s;
    ASSERT_TRUE(by.count("G07") && by.count("R02") && by.count("E11") && by.count("C03"));
    EXPECT_NEAR(by["G07"]->pseudorange_m, 22000000.125, kTolM);
    EXPECT_NEAR(by["G07"]->doppler_hz, -1200.25, 1e-9);
    EXPECT_STREQ(by["E11"]->code.data(), "C1X");
    EXPECT_NEAR(by["E11"]->cn0_dbhz, 40.0, 1e-9);
    EXPECT_STREQ(by["C03"]->code.data(), "C2I");
    EXPECT_TRUE(by["R02"]->has_glonass_channel);
    EXPECT_EQ(by["R02"]->glonass_channel, -4);
    auto has = [&](const char *word) {
        for (const auto &w : d.warnings)
            if (w.message.find(word) != std::string::npos) return true;
        return false;
    };
    EXPECT_TRUE(has("not declared")) << d.summary();
    EXPECT_TRUE(has("unknown or malformed satellite id")) << d.summary();
    EXPECT_TRUE(has("fewer satellites")) << d.summary();
    EXPECT_EQ(o.epochs[2].sats.size(), 1u);
}

TEST(RinexObsV3, BeidouRinex302CodeAndGlonassTimeSystem) {
    std::string f = header_line("     3.02           OBSERVATION DATA    M", "RINEX VERSION / TYPE");
    f += header_line("C    2 C1I S1I", "SYS / # / OBS TYPES");
    f += header_line("  2016     6     6    11    10   41.0000000     GLO", "TIME OF FIRST OBS");
    f += header_line("    17", "LEAP SECONDS");
    f += header_line("", "END OF HEADER");
    // RINEX's "GLO" time tags are UTC (RINEX 3.04 section 3.2; RTKLIB reads them so).
    f += ut_test::v3_epoch(2016, 6, 6, 11, 0, 0.0, 0, 1);
    f += obs_values({24000000.0, 35.0}, 0, "C06");
    Diagnostics d;
    const ObsFile o = parse_rinex_obs_text(f, {}, &d);
    ASSERT_EQ(o.epochs.size(), 1u) << d.summary();
    ASSERT_EQ(o.epochs[0].sats.size(), 1u);
    EXPECT_STREQ(o.epochs[0].sats[0].code.data(), "C1I");
    // 11:00 UTC = 11:00:17 GPST.
    EXPECT_NEAR(o.epochs[0].time.tow_s, 86400.0 + 11 * 3600.0 + 17.0, 1e-6);
}

// ---------------------------------------------------------------- navigation

namespace {

struct GpsRecord {
    int prn = 5;
    double af0 = -1.5e-5, af1 = 2.0e-12, af2 = 0.0;
    double orbit[28] = {};
};

std::string v2_gps_nav(const std::vector<GpsRecord> &recs, bool with_iono = true) {
    std::string f = header_line("     2              NAVIGATION DATA", "RINEX VERSION / TYPE");
    if (with_iono) {
        f += header_line("    0.1118D-07  0.2235D-07 -0.5960D-07 -0.1192D-06", "ION ALPHA");
        f += header_line("    0.1167D+06  0.1638D+06 -0.1311D+06 -0.4588D+06", "ION BETA");
    }
    f += header_line("    17", "LEAP SECONDS");
    f += header_line("", "END OF HEADER");
    for (const auto &r : recs) {
        char b[64];
        std::snprintf(b, sizeof b, "%2d 16  6  6  2  0  0.0", r.prn);
        f += std::string(b) + d19(r.af0) + d19(r.af1) + d19(r.af2) + "\n";
        for (int l = 0; l < 7; ++l) {
            f += "   ";
            for (int k = 0; k < 4; ++k) f += d19(r.orbit[4 * l + k]);
            f += "\n";
        }
    }
    return f;
}

GpsRecord typical_record() {
    GpsRecord r;
    double *o = r.orbit;
    o[0] = 24;         // IODE
    o[1] = 2.125;      // Crs
    o[2] = 4.4e-9;     // delta n
    o[3] = 2.37;       // M0
    o[4] = 9.1e-8;     // Cuc
    o[5] = 5.5e-3;     // e
    o[6] = 1.08e-5;    // Cus
    o[7] = 5153.648;   // sqrt A
    o[8] = 93600.0;    // toe (Monday 02:00)
    o[9] = -1.75e-7;   // Cic
    o[10] = -2.4;      // Omega0
    o[11] = -8.0e-8;   // Cis
    o[12] = 0.9645;    // i0
    o[13] = 173.8;     // Crc
    o[14] = 0.466;     // omega
    o[15] = -7.77e-9;  // Omega dot
    o[16] = 6.2e-10;   // IDOT
    o[17] = 1;         // codes on L2
    o[18] = 1900;      // week
    o[20] = 2.0;       // accuracy
    o[21] = 0;         // health
    o[22] = 5.12e-9;   // TGD
    o[23] = 24;        // IODC
    o[24] = 86400;     // transmission time
    o[25] = 4;         // fit interval
    return r;
}

}  // namespace

TEST(RinexNavV2, GpsRecordAndKlobuchar) {
    Diagnostics d;
    const NavData n = parse_rinex_nav_text(v2_gps_nav({typical_record()}), &d);
    EXPECT_EQ(d.warning_count, 0u) << d.summary();
    ASSERT_EQ(n.kepler.size(), 1u);
    const KeplerEphemeris &e = n.kepler[0];
    EXPECT_EQ(e.sat.str(), "G05");
    EXPECT_DOUBLE_EQ(e.af0_s, -1.5e-5);
    EXPECT_DOUBLE_EQ(e.sqrt_a_sqrt_m, 5153.648);
    EXPECT_DOUBLE_EQ(e.group_delay_s[0], 5.12e-9);
    EXPECT_EQ(e.iode, 24);
    EXPECT_EQ(e.toe.week, 1900);
    EXPECT_DOUBLE_EQ(e.toe.tow_s, 93600.0);
    EXPECT_EQ(e.toc.week, 1900);
    EXPECT_DOUBLE_EQ(e.toc.tow_s, 86400.0 + 7200.0);
    EXPECT_DOUBLE_EQ(e.fit_interval_h, 4.0);
    ASSERT_TRUE(n.klobuchar.valid);
    EXPECT_DOUBLE_EQ(n.klobuchar.alpha[0], 0.1118e-7);
    EXPECT_DOUBLE_EQ(n.klobuchar.beta[3], -0.4588e6);
}

TEST(RinexNavV2, BrokenRecordsAreSkippedWithWarnings) {
    GpsRecord good = typical_record();
    GpsRecord bad_orbit = typical_record();
    bad_orbit.prn = 7;
    bad_orbit.orbit[7] = -1.0;  // sqrt(A) negative: a corrupt record
    std::string f = v2_gps_nav({good, bad_orbit, good});
    // Truncate the third record after its fourth line.
    std::size_t pos = f.size();
    for (int i = 0; i < 5; ++i) pos = f.rfind('\n', pos - 1);
    f = f.substr(0, pos + 1);
    // And a wrong column in a fourth record: letters in a number field.
    GpsRecord fourth = typical_record();
    fourth.prn = 9;
    std::string rec = v2_gps_nav({fourth}, false);
    rec = rec.substr(rec.find("END OF HEADER") + 14);
    rec.replace(rec.find('\n') + 10, 4, "abcd");
    f += rec;
    Diagnostics d;
    const NavData n = parse_rinex_nav_text(f, &d);
    ASSERT_EQ(n.kepler.size(), 1u) << d.summary();
    EXPECT_EQ(n.skipped_records, 3u);
    EXPECT_EQ(d.warning_count, 3u) << d.summary();
    for (const auto &w : d.warnings) EXPECT_GT(w.line, 4u) << w.message;
}

TEST(RinexNavV2, Glonass) {
    std::string f = header_line("     2.01           GLONASS NAV DATA", "RINEX VERSION / TYPE");
    f += header_line("    17", "LEAP SECONDS");
    f += header_line("", "END OF HEADER");
    f += " 3 16  6  6  0 15  0.0" + d19(7.158e-5) + d19(9.09e-13) + d19(30.0) + "\n";
    f += "   " + d19(14260.2998) + d19(-1.3839) + d19(0.0) + d19(0.0) + "\n";
    f += "   " + d19(-5967.5078) + d19(2.4046) + d19(9.31e-10) + d19(5.0) + "\n";
    f += "   " + d19(20344.6069) + d19(1.6757) + d19(-2.79e-9) + d19(0.0) + "\n";
    Diagnostics d;
    const NavData n = parse_rinex_nav_text(f, &d);
    ASSERT_EQ(n.glonass.size(), 1u) << d.summary();
    const GlonassEphemeris &g = n.glonass[0];
    EXPECT_EQ(g.sat.str(), "R03");
    EXPECT_EQ(g.frequency_channel, 5);
    EXPECT_DOUBLE_EQ(g.pos_m[0], 14260299.8);
    EXPECT_DOUBLE_EQ(g.vel_m_s[2], 1675.7);
    EXPECT_DOUBLE_EQ(g.acc_m_s2[1], 9.31e-7);
    // 00:15:00 UTC + 17 s = GPST.
    EXPECT_EQ(g.toe.week, 1900);
    EXPECT_DOUBLE_EQ(g.toe.tow_s, 86400.0 + 900.0 + 17.0);
}

TEST(RinexNavV3, MixedWithBeidouTimeAndUnknownSystem) {
    std::string f = header_line("     3.03           N: GNSS NAV DATA    M: MIXED", "RINEX VERSION / TYPE");
    f += header_line("GPSA   0.1118D-07  0.2235D-07 -0.5960D-07 -0.1192D-06", "IONOSPHERIC CORR");
    f += header_line("GPSB   0.1167D+06  0.1638D+06 -0.1311D+06 -0.4588D+06", "IONOSPHERIC CORR");
    f += header_line("", "END OF HEADER");
    auto record = [](const std::string &head, const double *o) {
        std::string r = head + d19(1e-4) + d19(1e-12) + d19(0.0) + "\n";
        for (int l = 0; l < 7; ++l) {
            r += "    ";
            for (int k = 0; k < 4; ++k) r += d19(o[4 * l + k]);
            r += "\n";
        }
        return r;
    };
    GpsRecord c = typical_record();
    c.orbit[7] = 6493.4;    // BeiDou MEO-ish sqrt(A)
    c.orbit[8] = 7186.0;    // toe in BDT seconds of week (Monday 02:00 BDT would be 93600)
    c.orbit[18] = 544;      // BDT week = GPS week 1900
    c.orbit[22] = 2.0e-9;   // TGD1
    c.orbit[23] = -3.0e-9;  // TGD2
    f += record("C11 2016 06 05 02 00 00", c.orbit);  // Sunday 02:00 BDT
    f += record("X01 2016 06 05 02 00 00", c.orbit);
    GpsRecord e = typical_record();
    e.orbit[17] = 517;     // data sources: I/NAV E1-B + E5b, clock for E5b/E1
    e.orbit[22] = 1.0e-9;  // BGD E5a/E1
    e.orbit[23] = 1.5e-9;  // BGD E5b/E1
    e.orbit[8] = 86400.0 + 7200.0;
    f += record("E11 2016 06 06 02 00 00", e.orbit);
    Diagnostics d;
    const NavData n = parse_rinex_nav_text(f, &d);
    ASSERT_EQ(n.kepler.size(), 2u) << d.summary();
    EXPECT_EQ(d.warning_count, 1u) << d.summary();
    EXPECT_TRUE(n.klobuchar.valid);
    const KeplerEphemeris &bds = n.kepler[0];
    EXPECT_EQ(bds.sat.str(), "C11");
    // BDT + 14 s = GPST; BDT week 544 = GPS week 1900.
    EXPECT_EQ(bds.toe.week, 1900);
    EXPECT_DOUBLE_EQ(bds.toe.tow_s, 7200.0);
    EXPECT_DOUBLE_EQ(bds.toc.tow_s, 7214.0);
    EXPECT_DOUBLE_EQ(bds.group_delay_s[0], 2.0e-9);
    EXPECT_DOUBLE_EQ(bds.group_delay_s[1], -3.0e-9);
    const KeplerEphemeris &gal = n.kepler[1];
    EXPECT_EQ(gal.data_sources, 517);
    EXPECT_DOUBLE_EQ(gal.group_delay_s[1], 1.5e-9);
}

// ---------------------------------------------------------------- truth

TEST(Truth, Point3NeedsStartAndInterpolates) {
    const std::string text =
        "point3 0 3785108.0 899901.0 5037234.0 0 0 0\n"
        "point3 0.5 3785110.0 899903.0 5037236.0 0 0 0\n"
        "point3 oops 1 2\n"
        "point3 1.0 1.0 2.0 3.0\n";  // not near the Earth
    {
        std::istringstream in(text);
        Diagnostics d;
        const Truth t = parse_truth(in, {}, &d);
        EXPECT_TRUE(t.samples.empty());
        EXPECT_EQ(d.warning_count, 1u);
    }
    std::istringstream in(text);
    Diagnostics d;
    TruthReadOptions o;
    o.point3_start = GpsTime{1900, 126641.7};
    const Truth t = parse_truth(in, o, &d);
    EXPECT_EQ(t.format, TruthFormat::Point3);
    ASSERT_EQ(t.samples.size(), 2u);
    EXPECT_EQ(d.warning_count, 2u) << d.summary();
    EXPECT_EQ(d.warnings[0].line, 3u);
    const auto p = t.position_at(GpsTime{1900, 126641.95});
    ASSERT_TRUE(p.has_value());
    EXPECT_NEAR((*p)(0), 3785109.0, 1e-6);
    EXPECT_NEAR((*p)(2), 5037235.0, 1e-6);
    EXPECT_FALSE(t.position_at(GpsTime{1900, 126643.0}).has_value());
}

TEST(Truth, GeodeticAndEcefCsv) {
    std::istringstream geo(
        "gps_week,tow_s,lat_deg,lon_deg,height_m,lateral_offset_m,arc_id,heading_deg,speed_m_s\n"
        "1900,100.0,0.0,0.0,0.0,1.5,42,90.0,10.0\n"
        "1900,100.2,0.0,,0.0,,,,\n");
    Diagnostics d;
    const Truth t = parse_truth(geo, {}, &d);
    EXPECT_EQ(t.format, TruthFormat::GeodeticCsv);
    ASSERT_EQ(t.samples.size(), 1u);
    EXPECT_EQ(d.warning_count, 1u);
    EXPECT_NEAR(t.samples[0].ecef_m(0), 6378137.0, 1e-6);  // on the equator at lon 0: x = a
    EXPECT_EQ(t.samples[0].arc_id, 42);
    EXPECT_DOUBLE_EQ(t.samples[0].lateral_offset_m, 1.5);

    std::istringstream ecef("gps_week,tow_s,x_m,y_m,z_m\n1900,5.5,3785108.1,899901.5,5037234.4\n");
    const Truth e = parse_truth(ecef, {}, nullptr);
    EXPECT_EQ(e.format, TruthFormat::EcefCsv);
    ASSERT_EQ(e.samples.size(), 1u);
    EXPECT_DOUBLE_EQ(e.samples[0].ecef_m(1), 899901.5);
}

TEST(GpsTimeTest, CalendarAndLeapSeconds) {
    const GpsTime t = GpsTime::from_calendar(1980, 1, 6, 0, 0, 0.0);
    EXPECT_EQ(t.week, 0);
    EXPECT_DOUBLE_EQ(t.tow_s, 0.0);
    const GpsTime u = gps_from_utc(2016, 6, 6, 0, 0, 0.0);
    EXPECT_EQ(u.week, 1900);
    EXPECT_DOUBLE_EQ(u.tow_s, 86400.0 + 17.0);
    EXPECT_EQ(gps_minus_utc_s(GpsTime{1900, 0.0}), 17);
    EXPECT_EQ(gps_minus_utc_s(GpsTime::from_calendar(2017, 1, 2, 0, 0, 0.0)), 18);
    const GpsTime w = GpsTime{1900, 604799.5}.plus_seconds(1.0);
    EXPECT_EQ(w.week, 1901);
    EXPECT_NEAR(w.tow_s, 0.5, 1e-9);
}

// ------------------------------------------------- blank, spare and odd fields

namespace {

// The 19 columns of value `index` (3 on the first line, then 4 per line) of the first
// record after the header of a v2_gps_nav() file, replaced by `text`.
std::string with_field(std::string f, int index, const std::string &text) {
    std::size_t pos = f.find("END OF HEADER");
    pos = f.find('\n', pos) + 1;
    const int line = index < 3 ? 0 : 1 + (index - 3) / 4;
    for (int i = 0; i < line; ++i) pos = f.find('\n', pos) + 1;
    const std::size_t col = index < 3 ? 22 + 19 * static_cast<std::size_t>(index)
                                      : 3 + 19 * static_cast<std::size_t>((index - 3) % 4);
    f.replace(pos + col, 19, text);
    return f;
}

std::string corpus(const std::string &name) {
    return ut_test::data_dir() + "/rinex-corpus/" + name;
}

bool exists(const std::string &path) { return std::ifstream(path).good(); }

}  // namespace

TEST(RinexNavV2, BlankRequiredFieldDropsTheRecordWithAWarning) {
    GpsRecord second = typical_record();
    second.prn = 7;
    const std::string good = v2_gps_nav({typical_record(), second});
    // Cuc (value 7) blank in the first record: read as 0 it would move the orbit silently.
    Diagnostics d;
    const NavData n = parse_rinex_nav_text(with_field(good, 7, std::string(19, ' ')), &d);
    ASSERT_EQ(n.kepler.size(), 1u) << d.summary();
    EXPECT_EQ(n.kepler[0].sat.str(), "G07");
    EXPECT_EQ(n.skipped_records, 1u);
    ASSERT_EQ(d.warning_count, 1u);
    EXPECT_NE(d.warnings[0].message.find("blank"), std::string::npos) << d.summary();
    EXPECT_EQ(d.warnings[0].line, 8u);  // the record's third line, where Cuc is
    // A blank clock drift (value 1) likewise.
    Diagnostics d2;
    EXPECT_EQ(parse_rinex_nav_text(with_field(good, 1, std::string(19, ' ')), &d2).kepler.size(), 1u);
    EXPECT_EQ(d2.warning_count, 1u);
    // Blank spares (29, 30) and a blank fit interval (28) are what the format allows.
    std::string spares = with_field(good, 30, std::string(19, ' '));
    spares = with_field(with_field(spares, 29, std::string(19, ' ')), 28, std::string(19, ' '));
    Diagnostics d3;
    const NavData n3 = parse_rinex_nav_text(spares, &d3);
    EXPECT_EQ(n3.kepler.size(), 2u) << d3.summary();
    EXPECT_EQ(d3.warning_count, 0u) << d3.summary();
}

TEST(RinexNavV2, GarbageInSpareFieldsIsNotRead) {
    const std::string good = v2_gps_nav({typical_record()});
    // As IGS's brdc3050.12n has them: Fortran leftovers without an exponent letter.
    const std::string f = with_field(with_field(good, 29, " 0.499063314480-269"), 30, " 0.664593648549-315");
    Diagnostics d;
    const NavData n = parse_rinex_nav_text(f, &d);
    ASSERT_EQ(n.kepler.size(), 1u) << d.summary();
    EXPECT_EQ(d.warning_count, 0u) << d.summary();
    EXPECT_DOUBLE_EQ(n.kepler[0].fit_interval_h, 4.0);
    // The same garbage in a field that is read still drops the record.
    Diagnostics d2;
    EXPECT_EQ(parse_rinex_nav_text(with_field(good, 28, " 0.499063314480-269"), &d2).kepler.size(), 0u);
    EXPECT_EQ(d2.warning_count, 1u);
}

TEST(RinexNavV2, IgsBroadcastFileWithGarbageSparesKeepsEveryRecord) {
    const std::string path = corpus("brdc3050.12n");
    if (!exists(path)) GTEST_SKIP() << "rinex corpus not found under UT_DATA_DIR";
    Diagnostics d;
    const NavData n = read_rinex_nav(path, &d);
    // RTKLIB 2.4.3 (rnx2rtkp -x 4: "decode_eph" lines) decodes 423 GPS records.
    EXPECT_EQ(n.kepler.size(), 423u) << d.summary();
    EXPECT_EQ(n.skipped_records, 0u) << d.summary();
}

TEST(RinexNavV2, GlonassChannelWrittenAs256PlusK) {
    std::string f = header_line("     2.01           GLONASS NAV DATA", "RINEX VERSION / TYPE");
    f += header_line("    17", "LEAP SECONDS");
    f += header_line("", "END OF HEADER");
    f += " 3 16  6  6  0 15  0.0" + d19(7.158e-5) + d19(9.09e-13) + d19(30.0) + "\n";
    f += "   " + d19(14260.2998) + d19(-1.3839) + d19(0.0) + d19(0.0) + "\n";
    f += "   " + d19(-5967.5078) + d19(2.4046) + d19(9.31e-10) + d19(253.0) + "\n";
    f += "   " + d19(20344.6069) + d19(1.6757) + d19(-2.79e-9) + d19(0.0) + "\n";
    Diagnostics d;
    const NavData n = parse_rinex_nav_text(f, &d);
    ASSERT_EQ(n.glonass.size(), 1u) << d.summary();
    EXPECT_EQ(n.glonass[0].frequency_channel, -3);
}

TEST(RinexNavV2, IgsGlonassFilesWithChannelsAbove128KeepEveryRecord) {
    // Record counts of RTKLIB 2.4.3 (rnx2rtkp -x 4: "decode_geph" lines).
    const std::pair<const char *, std::size_t> files[] = {{"brdc3050.12g", 1143}, {"brdc0910.09g", 912}};
    for (const auto &[name, rtklib_records] : files) {
        const std::string path = corpus(name);
        if (!exists(path)) GTEST_SKIP() << "rinex corpus not found under UT_DATA_DIR";
        Diagnostics d;
        const NavData n = read_rinex_nav(path, &d);
        EXPECT_EQ(n.glonass.size(), rtklib_records) << name << "\n" << d.summary();
        EXPECT_EQ(n.skipped_records, 0u) << name << "\n" << d.summary();
        for (const auto &g : n.glonass) {
            EXPECT_GE(g.frequency_channel, -7) << name << ":" << g.line;
            EXPECT_LE(g.frequency_channel, 13) << name << ":" << g.line;
        }
    }
}

TEST(RinexObsV2, GlonassFileWithBlankTimeSystemIsInUtc) {
    // RINEX 2.11 table A1: the time system defaults to GLO (= UTC) in a pure GLONASS file.
    std::string f = header_line("     2.11           OBSERVATION DATA    R (GLONASS)", "RINEX VERSION / TYPE");
    f += header_line("     1    C1", "# / TYPES OF OBSERV");
    f += header_line("  2016     6     6    11    10   41.0000000", "TIME OF FIRST OBS");
    f += header_line("", "END OF HEADER");
    f += ut_test::v2_epoch(16, 6, 6, 11, 0, 0.0, 0, {"R05"});
    f += obs_values({21000000.0}, 5);
    Diagnostics d;
    const ObsFile o = parse_rinex_obs_text(f, {}, &d);
    ASSERT_EQ(o.epochs.size(), 1u) << d.summary();
    EXPECT_EQ(o.header.time_system, "GLO");
    // 2016-06-06 11:00:00 UTC = Monday 11:00:17 GPST (17 leap seconds since mid 2015).
    EXPECT_NEAR(o.epochs[0].time.tow_s, 86400.0 + 11 * 3600.0 + 17.0, 1e-6);
    // A GPS file with a blank time system stays in GPS time.
    std::string g = header_line("     2.11           OBSERVATION DATA    G (GPS)", "RINEX VERSION / TYPE");
    g += f.substr(f.find('\n') + 1);
    g.replace(g.find("R05"), 3, "G05");
    const ObsFile og = parse_rinex_obs_text(g, {}, &d);
    ASSERT_EQ(og.epochs.size(), 1u) << d.summary();
    EXPECT_NEAR(og.epochs[0].time.tow_s, 86400.0 + 11 * 3600.0, 1e-6);
}

TEST(RinexObsV2, GeorinexDefaultTimeSystemFileIsInUtc) {
    const std::string path = corpus("default_time_system2.10o");
    if (!exists(path)) GTEST_SKIP() << "rinex corpus not found under UT_DATA_DIR";
    Diagnostics d;
    const ObsFile o = read_rinex_obs(path, {}, &d);
    ASSERT_FALSE(o.epochs.empty()) << d.summary();
    // First epoch 2010-03-05 00:00:30 UTC; GPS-UTC was 15 s: week 1573, 432045 s.
    EXPECT_EQ(o.epochs[0].time.week, 1573);
    EXPECT_NEAR(o.epochs[0].time.tow_s, 432045.0, 1e-6);
}
