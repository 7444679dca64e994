// Broadcast orbits, clocks and corrections against independent answers: closed-form
// orbits, hand-computed atmosphere values, physics identities, and the IGS precise
// orbits (SP3) of the Berlin day.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>

#include "core/angles.hpp"
#include "core/geodesy.hpp"
#include "ut/gnss/corrections.hpp"
#include "ut/gnss/ephemeris.hpp"
#include "ut/gnss/sp3.hpp"
#include "common/data_dir.hpp"

using namespace ut::gnss;

namespace {

KeplerEphemeris circular_equatorial(double sqrt_a, double m0_rad, double omega0_rad) {
    KeplerEphemeris e;
    e.sat = SatId{System::Gps, 1};
    e.toe = GpsTime{1900, 7200.0};
    e.toc = e.toe;
    e.toe_sow = 7200.0;
    e.sqrt_a_sqrt_m = sqrt_a;
    e.m0_rad = m0_rad;
    e.omega0_rad = omega0_rad;
    return e;
}

std::string data_dir() {
    return ut_test::data_dir() + "/gnss/berlin-potsdamer-2016/";
}

bool exists(const std::string &p) {
    return std::ifstream(p).good();
}

}  // namespace

TEST(KeplerOrbit, CircularEquatorialOrbitMatchesClosedForm) {
    // e = 0, i = 0, no harmonics: the satellite is at radius A, at argument M0 + n tk,
    // and the Earth-fixed longitude of the node is Omega0 - we (tk + toe).
    const double sqrt_a = 5153.6;
    const KeplerEphemeris e = circular_equatorial(sqrt_a, 0.3, 1.1);
    const double a = sqrt_a * sqrt_a;
    const double n = std::sqrt(3.986005e14 / (a * a * a));
    for (double tk : {-3600.0, 0.0, 1234.5, 7000.0}) {
        SatState s;
        ASSERT_EQ(kepler_state(e, e.toe.plus_seconds(tk), &s), EphemerisStatus::Ok);
        const double lon = 0.3 + n * tk + 1.1 - 7.2921151467e-5 * (tk + 7200.0);
        EXPECT_NEAR(s.pos_ecef_m(0), a * std::cos(lon), 1e-4);
        EXPECT_NEAR(s.pos_ecef_m(1), a * std::sin(lon), 1e-4);
        EXPECT_NEAR(s.pos_ecef_m(2), 0.0, 1e-6);
        // In the rotating frame the speed is (n - we) * A.
        EXPECT_NEAR(s.vel_ecef_m_s.norm(), (n - 7.2921151467e-5) * a, 1e-3);
        EXPECT_NEAR(s.relativistic_s, 0.0, 1e-15);
    }
}

TEST(KeplerOrbit, RelativisticTermEqualsMinusTwoRDotVOverC2) {
    // -2 r.v / c^2 in an inertial frame equals F e sqrt(A) sin E; the rotating-frame
    // velocity differs by w x r, which is orthogonal to r, so r.v is the same.
    KeplerEphemeris e = circular_equatorial(5153.6, 0.3, 1.1);
    e.e = 0.02;
    e.i0_rad = 0.96;
    e.omega_rad = 0.7;
    for (double tk : {0.0, 1800.0, 5000.0}) {
        SatState s;
        ASSERT_EQ(kepler_state(e, e.toe.plus_seconds(tk), &s), EphemerisStatus::Ok);
        const double expected =
            -2.0 * s.pos_ecef_m.dot(s.vel_ecef_m_s) / (ut::kSpeedOfLight_m_s * ut::kSpeedOfLight_m_s);
        EXPECT_NEAR(s.relativistic_s, expected, 1e-12);
        EXPECT_GT(std::fabs(s.relativistic_s), 1e-9);  // e = 0.02 gives ~ 20 ns
    }
}

TEST(KeplerOrbit, ClockPolynomialAndGroupDelay) {
    KeplerEphemeris e = circular_equatorial(5153.6, 0.0, 0.0);
    e.af0_s = 1e-4;
    e.af1_s_s = 1e-11;
    e.af2_s_s2 = 1e-18;
    e.group_delay_s = {-4.0e-9, 0.0};
    SatState s;
    ASSERT_EQ(kepler_state(e, e.toc.plus_seconds(1000.0), &s), EphemerisStatus::Ok);
    EXPECT_NEAR(s.clock_bias_s, 1e-4 + 1e-8 + 1e-12, 1e-15);
    EXPECT_NEAR(s.clock_drift_s_s, 1e-11 + 2e-15, 1e-17);
    EXPECT_DOUBLE_EQ(s.group_delay_s, -4.0e-9);
}

TEST(EphemerisSelection, ReasonsAndClosestToe) {
    EphemerisStore store;
    SatState s;
    EXPECT_EQ(store.satellite_state(SatId{System::Gps, 1}, GpsTime{1900, 0.0}, &s),
              EphemerisStatus::NoEphemeris);
    EXPECT_EQ(store.satellite_state(SatId{System::Sbas, 20}, GpsTime{1900, 0.0}, &s),
              EphemerisStatus::UnsupportedSystem);
    KeplerEphemeris a = circular_equatorial(5153.6, 0.0, 0.0);
    a.toe = a.toc = GpsTime{1900, 7200.0};
    a.iode = 1;
    KeplerEphemeris b = a;
    b.toe = b.toc = GpsTime{1900, 14400.0};
    b.iode = 2;
    KeplerEphemeris sick = a;
    sick.toe = sick.toc = GpsTime{1900, 36000.0};
    sick.health = 1;
    sick.iode = 3;
    store.add(a);
    store.add(b);
    store.add(sick);
    const KeplerEphemeris *k = nullptr;
    ASSERT_EQ(store.select(a.sat, GpsTime{1900, 10000.0}, &k, nullptr), EphemerisStatus::Ok);
    EXPECT_EQ(k->iode, 1);
    ASSERT_EQ(store.select(a.sat, GpsTime{1900, 11000.0}, &k, nullptr), EphemerisStatus::Ok);
    EXPECT_EQ(k->iode, 2);
    EXPECT_EQ(store.select(a.sat, GpsTime{1900, 36000.0}, &k, nullptr), EphemerisStatus::Unhealthy);
    EXPECT_EQ(store.select(a.sat, GpsTime{1900, 14400.0 + 7201.0}, &k, nullptr),
              EphemerisStatus::OutsideFitInterval);
    EXPECT_EQ(store.select(a.sat, GpsTime{1899, 14400.0}, &k, nullptr), EphemerisStatus::OutsideFitInterval);
}

TEST(Sagnac, RotationDuringFlight) {
    // 75 ms at 7.2921151467e-5 rad/s: 5.469e-6 rad; a satellite on the x axis at
    // 26,000 km moves by -142.2 m along y in the later frame.
    const Eigen::Vector3d p(26.0e6, 0.0, 1.0e6);
    const Eigen::Vector3d r = rotate_to_reception_frame(p, 0.075);
    EXPECT_NEAR(r(1), -26.0e6 * 0.075 * 7.2921151467e-5, 1e-3);
    EXPECT_NEAR(r(0), 26.0e6, 1e-3);
    EXPECT_DOUBLE_EQ(r(2), 1.0e6);
}

TEST(Klobuchar, NightAndAfternoonValues) {
    KlobucharParams k;
    k.valid = true;
    // Zero amplitude: the constant night-time 5 ns times the obliquity F.
    // At zenith E = 0.5 semicircles, F = 1 + 16 (0.03)^3 = 1.000432.
    const double night = 299792458.0 * 5e-9 * 1.000432;
    EXPECT_NEAR(klobuchar_delay_m(k, GpsTime{1900, 0.0}, 0.9, 0.2, 0.0, ut::kPi / 2), night, 1e-6);
    // alpha0 = 1e-8 s, local time 14:00 at the pierce point (x = 0): F (5 ns + 10 ns).
    // At zenith psi = 0.0137/0.61 - 0.022 = 0.000459 semicircles: the pierce point is
    // the receiver's, so lon 0 and tow 50400 s give local time 14:00 exactly.
    k.alpha = {1e-8, 0.0, 0.0, 0.0};
    k.beta = {72000.0, 0.0, 0.0, 0.0};
    EXPECT_NEAR(klobuchar_delay_m(k, GpsTime{1900, 50400.0}, 0.0, 0.0, 0.0, ut::kPi / 2),
                299792458.0 * 15e-9 * 1.000432, 1e-6);
    KlobucharParams invalid;
    EXPECT_TRUE(std::isnan(klobuchar_delay_m(invalid, GpsTime{1900, 0.0}, 0.9, 0.2, 0.0, 1.0)));
}

TEST(Saastamoinen, ZenithSeaLevelHandValue) {
    // p = 1013.25 hPa, T = 288.16 K, e = 6.108 * 0.7 * exp((17.15 T - 4684) / (T - 38.45))
    // = 12.0124 hPa; at 45 deg latitude cos(2 lat) = 0:
    // dry = 0.0022768 * 1013.25 = 2.30698 m, wet = 0.002277 (1255 / T + 0.05) e = 0.12050 m.
    EXPECT_NEAR(saastamoinen_delay_m(ut::kPi / 4, 0.0, ut::kPi / 2), 2.30698 + 0.12050, 2e-4);
    // The mapping is 1 / cos(zenith): at 30 deg elevation twice the zenith value.
    EXPECT_NEAR(saastamoinen_delay_m(ut::kPi / 4, 0.0, ut::kPi / 6),
                2.0 * saastamoinen_delay_m(ut::kPi / 4, 0.0, ut::kPi / 2), 1e-9);
    EXPECT_EQ(saastamoinen_delay_m(0.5, 0.0, -0.1), 0.0);
    EXPECT_EQ(saastamoinen_delay_m(0.5, 20000.0, 1.0), 0.0);
}

// The real day: broadcast against the IGS/GFZ precise orbit, an independent product.
class PreciseOrbit : public ::testing::Test {
  protected:
    void SetUp() override {
        dir_ = data_dir();
        if (!exists(dir_ + "gbm19001.sp3") || !exists(dir_ + "brdc1580.16n"))
            GTEST_SKIP() << "Berlin data not found under UT_DATA_DIR (" << dir_ << ")";
        sp3_ = read_sp3(dir_ + "gbm19001.sp3");
        store_.add(read_rinex_nav(dir_ + "brdc1580.16n"));
        store_.add(read_rinex_nav(dir_ + "brdc1580.16g"));
        store_.add(read_rinex_nav(dir_ + "BRDC00WRD_U_20161580000_01D_MN.rnx"));
    }
    std::string dir_;
    Sp3File sp3_;
    EphemerisStore store_;
};

TEST_F(PreciseOrbit, GpsWithinAFewMetres) {
    int checked = 0;
    double worst = 0.0;
    std::vector<double> clock_diff_m;
    // Two hours around the drive (11:10 GPST), every 15 minutes.
    for (const auto &kv : sp3_.records) {
        if (kv.first.system != System::Gps) continue;
        for (const Sp3Record &r : kv.second) {
            if (r.time.tow_s < 86400.0 + 10 * 3600.0 || r.time.tow_s > 86400.0 + 12 * 3600.0) continue;
            SatState s;
            if (store_.satellite_state(kv.first, r.time, &s) != EphemerisStatus::Ok) continue;
            // Broadcast orbits refer to the antenna phase centre, SP3 to the centre of mass
            // (about 1 m apart for GPS), and the broadcast error itself is ~1 m.
            const double d = (s.pos_ecef_m - r.pos_ecef_m).norm();
            EXPECT_LT(d, 5.0) << kv.first.str() << " at " << r.time.tow_s;
            worst = std::max(worst, d);
            if (r.has_clock)
                clock_diff_m.push_back((s.clock_bias_s - s.relativistic_s - r.clock_s) * 299792458.0);
            ++checked;
        }
    }
    EXPECT_GT(checked, 200);
    // Precise clocks have their own reference: compare after removing the median.
    ASSERT_FALSE(clock_diff_m.empty());
    std::vector<double> c = clock_diff_m;
    std::nth_element(c.begin(), c.begin() + c.size() / 2, c.end());
    const double med = c[c.size() / 2];
    std::vector<double> dev;
    for (double v : clock_diff_m) dev.push_back(std::fabs(v - med));
    std::nth_element(dev.begin(), dev.begin() + dev.size() / 2, dev.end());
    EXPECT_LT(dev[dev.size() / 2], 3.0);
    RecordProperty("gps_worst_orbit_m", std::to_string(worst));
}

TEST_F(PreciseOrbit, GlonassRungeKuttaWithinTenMetres) {
    int checked = 0;
    for (const auto &kv : sp3_.records) {
        if (kv.first.system != System::Glonass) continue;
        for (const Sp3Record &r : kv.second) {
            if (r.time.tow_s < 86400.0 + 10 * 3600.0 || r.time.tow_s > 86400.0 + 12 * 3600.0) continue;
            SatState s;
            if (store_.satellite_state(kv.first, r.time, &s) != EphemerisStatus::Ok) continue;
            EXPECT_LT((s.pos_ecef_m - r.pos_ecef_m).norm(), 10.0) << kv.first.str() << " at " << r.time.tow_s;
            ++checked;
        }
    }
    EXPECT_GT(checked, 100);
}

TEST_F(PreciseOrbit, GalileoAndBeidouIncludingGeoNearToe) {
    // The concatenated mixed file has few records, so compare where the record is fresh
    // (|t - toe| < 1 h). A GEO without the -5 deg rotation would be kilometres off.
    int checked = 0, geo = 0;
    for (const auto &kv : sp3_.records) {
        if (kv.first.system != System::Galileo && kv.first.system != System::Beidou) continue;
        for (const Sp3Record &r : kv.second) {
            SatState s;
            if (store_.satellite_state(kv.first, r.time, &s) != EphemerisStatus::Ok) continue;
            if (std::fabs(s.toe_age_s) > 3600.0) continue;
            // BeiDou broadcast orbits in 2016 and the satellites' antenna offsets
            // (up to ~2 m) leave a few metres.
            EXPECT_LT((s.pos_ecef_m - r.pos_ecef_m).norm(), 10.0) << kv.first.str() << " at " << r.time.tow_s;
            ++checked;
            if (kv.first.system == System::Beidou && kv.first.prn <= 5) ++geo;
        }
    }
    EXPECT_GT(checked, 20);
    EXPECT_GT(geo, 0);
}
