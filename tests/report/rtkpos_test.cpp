// The RTKLIB .pos reader on hand-written files (xyz and llh, GPST/UTC, week/tow and
// calendar times, header lines, bad lines) and the epochs.csv rows with errors worked
// out by hand against a two-sample truth.
#include <cmath>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "rtklib_pos.hpp"

namespace {

constexpr double kA_m = 6378137.0;
constexpr double kE2 = 6.69437999014e-3;  // WGS84 first eccentricity squared
constexpr double kDeg = 3.14159265358979323846 / 180.0;

// WGS84 geodetic -> ECEF, written out here (not the SDK's geodesy).
Eigen::Vector3d ecef_of(double lat_deg, double lon_deg, double h_m) {
    const double lat = lat_deg * kDeg, lon = lon_deg * kDeg;
    const double n = kA_m / std::sqrt(1.0 - kE2 * std::sin(lat) * std::sin(lat));
    return {(n + h_m) * std::cos(lat) * std::cos(lon), (n + h_m) * std::cos(lat) * std::sin(lon),
            (n * (1.0 - kE2) + h_m) * std::sin(lat)};
}

const char *const kXyzPos =
    "% program   : RTKLIB ver.2.4.3\n"
    "% inp file  : rover.obs\n"
    "% obs start : 2016/06/06 11:10:41.7 GPST (week1900 126641.7s)\n"
    "% obs end   : 2016/06/06 11:15:25.1 GPST (week1900 126925.1s)\n"
    "% pos mode  : Single\n"
    "%\n"
    "% (x/y/z-ecef=WGS84,Q=1:fix,2:float,3:sbas,4:dgps,5:single,6:ppp,ns=# of satellites)\n"
    "%  GPST              x-ecef(m)      y-ecef(m)      z-ecef(m)   Q  ns   sdx(m)   sdy(m)   sdz(m)  "
    "sdxy(m)  "
    "sdyz(m)  sdzx(m) age(s)  ratio\n"
    "1900 126670.600   3785111.4124    899850.8451   5037324.4005   5  12   4.5566   3.2519   4.4297   "
    "3.0748   "
    "2.6000   3.6652   0.00    0.0\n"
    "1900 126670.800   garbage    899852.5397   5037324.4551   5  12\n"
    "\n"
    "1900 126671.000   3785094.0361    899852.8183   5037320.3441   4   7   4.7868   3.2972   4.4664   "
    "2.9422   "
    "2.5399   3.7776   0.00    0.0\r\n";

TEST(RtklibPos, XyzWithHeaderQualityAndABadLine) {
    std::istringstream in(kXyzPos);
    ut::gnss::Diagnostics diag;
    const ut_report::PosFile pos = ut_report::parse_pos(in, &diag);
    EXPECT_EQ(pos.coordinates, ut_report::PosFile::Coordinates::kEcef);
    ASSERT_TRUE(pos.obs_start.has_value());
    EXPECT_EQ(pos.obs_start->week, 1900);
    EXPECT_NEAR(pos.obs_start->tow_s, 126641.7, 1e-9);
    ASSERT_EQ(pos.epochs.size(), 2u);
    EXPECT_EQ(diag.warning_count, 1u);  // the "garbage" line
    EXPECT_EQ(pos.epochs[0].time.week, 1900);
    EXPECT_NEAR(pos.epochs[0].time.tow_s, 126670.6, 1e-9);
    EXPECT_NEAR(pos.epochs[0].ecef_m.x(), 3785111.4124, 1e-6);
    EXPECT_NEAR(pos.epochs[0].ecef_m.z(), 5037324.4005, 1e-6);
    EXPECT_EQ(pos.epochs[0].quality, 5);
    EXPECT_EQ(pos.epochs[0].num_sats, 12);
    EXPECT_EQ(pos.epochs[1].quality, 4);
    EXPECT_EQ(pos.epochs[1].num_sats, 7);
    EXPECT_NEAR(pos.epochs[1].time.tow_s, 126671.0, 1e-9);
}

TEST(RtklibPos, LlhDegreesWithCalendarTimes) {
    // 2016-06-06 is a Monday: tow = 86400 + 11 h 10 min 41.7 s = 126641.7.
    const std::string text =
        "% (lat/lon/height=WGS84/ellipsoidal,Q=1:fix,2:float,3:sbas,4:dgps,5:single,6:ppp,ns=# of "
        "satellites)\n"
        "%  GPST                  latitude(deg) longitude(deg)  height(m)   Q  ns   sdn(m)   sde(m)   sdu(m) "
        " "
        "sdne(m)  sdeu(m)  sdun(m) age(s)  ratio\n"
        "2016/06/06 11:10:41.700   52.505000000   13.372000000    80.0000   5   9   4.1   3.0   8.2  -1.0   "
        "0.5  "
        "1.2   0.00    0.0\n";
    std::istringstream in(text);
    ut::gnss::Diagnostics diag;
    const ut_report::PosFile pos = ut_report::parse_pos(in, &diag);
    EXPECT_EQ(diag.warning_count, 0u) << diag.summary();
    EXPECT_EQ(pos.coordinates, ut_report::PosFile::Coordinates::kLlhDeg);
    ASSERT_EQ(pos.epochs.size(), 1u);
    EXPECT_EQ(pos.epochs[0].time.week, 1900);
    EXPECT_NEAR(pos.epochs[0].time.tow_s, 126641.7, 1e-6);
    EXPECT_LT((pos.epochs[0].ecef_m - ecef_of(52.505, 13.372, 80.0)).norm(), 1e-4);
    EXPECT_EQ(pos.epochs[0].num_sats, 9);
}

TEST(RtklibPos, LlhDmsInUtcIsShiftedByTheLeapSeconds) {
    // GPST - UTC = 17 s in June 2016; 52 30 18 = 52.505 deg, -0 30 0 = -0.5 deg.
    const std::string text =
        "%  UTC                   latitude(d'\")   longitude(d'\")  height(m)   Q  ns   sdn(m)   sde(m)   "
        "sdu(m)  "
        "sdne(m)  sdeu(m)  sdun(m) age(s)  ratio\n"
        "2016/06/06 11:10:24.700   52 30 18.0000   -0 30  0.0000    80.0000   5   9   4.1   3.0   8.2  -1.0  "
        " "
        "0.5  1.2   0.00    0.0\n";
    std::istringstream in(text);
    ut::gnss::Diagnostics diag;
    const ut_report::PosFile pos = ut_report::parse_pos(in, &diag);
    EXPECT_EQ(diag.warning_count, 0u) << diag.summary();
    EXPECT_EQ(pos.coordinates, ut_report::PosFile::Coordinates::kLlhDms);
    EXPECT_EQ(pos.time_system, ut_report::PosFile::TimeSystem::kUtc);
    ASSERT_EQ(pos.epochs.size(), 1u);
    EXPECT_NEAR(pos.epochs[0].time.tow_s, 126641.7, 1e-6);
    EXPECT_LT((pos.epochs[0].ecef_m - ecef_of(52.505, -0.5, 80.0)).norm(), 1e-4);
}

TEST(RtklibPos, EnuBaselineOutputIsRefused) {
    std::istringstream in("%  GPST   e-baseline(m)  n-baseline(m)  u-baseline(m)   Q  ns\n");
    EXPECT_THROW(ut_report::parse_pos(in, nullptr), std::runtime_error);
}

TEST(RtklibPos, ErrorsAgainstTheInterpolatedTruthInEnu) {
    // Truth at lat 0, lon 0 (ECEF (a, 0, 0)) moving 2 m along +y (east) in one second. At
    // t = 100.5 it is at (a, 1, 0). In ENU there east = y, north = z, up = x, so the solution
    // (a + 3, 5, 12) is off by E 4, N 12, U 3: horizontal sqrt(16 + 144), 3D 13.
    std::istringstream truth_text(
        "gps_week,tow_s,x_m,y_m,z_m\n"
        "2000,100.000,6378137.000,0.000,0.000\n"
        "2000,101.000,6378137.000,2.000,0.000\n");
    const ut::gnss::Truth truth = ut::gnss::parse_truth(truth_text);
    ASSERT_EQ(truth.samples.size(), 2u);
    std::istringstream pos_text(
        "%  GPST              x-ecef(m)      y-ecef(m)      z-ecef(m)   Q  ns\n"
        "2000 100.500   6378140.0000    5.0000   12.0000   5  6\n"
        "2000 250.000   6378140.0000    5.0000   12.0000   5  6\n");  // outside the truth
    const ut_report::PosFile pos = ut_report::parse_pos(pos_text, nullptr);
    ASSERT_EQ(pos.epochs.size(), 2u);
    const ut_report::PosConversion c = ut_report::pos_to_epochs_csv(pos, &truth, "rtklib");
    EXPECT_EQ(c.rows, 2);
    EXPECT_EQ(c.with_truth, 1);
    std::istringstream lines(c.csv);
    std::string header, first, second;
    std::getline(lines, header);
    std::getline(lines, first);
    std::getline(lines, second);
    EXPECT_EQ(header,
              "gps_week,tow_s,mode,status,lat_deg,lon_deg,height_m,num_used,hpl_m,vpl_m,utpl_3d_m,utpl_h_m,"
              "utpl_v_m,arc_id,err_e_m,err_n_m,err_u_m,err_h_m,err_3d_m");
    // The position of (a + 3, 5, 12) is within 1e-9 deg of lat 12/a rad, lon 5/(a + 3) rad: not
    // compared as text; the rest is.
    const std::string tail_first = first.substr(first.find(",6,"));
    EXPECT_EQ(tail_first, ",6,,,,,,,4.000,12.000,3.000,12.649,13.000");
    EXPECT_EQ(first.substr(0, 25), "2000,100.500,rtklib,ok,0.");
    EXPECT_EQ(second.substr(second.size() - 5), ",,,,,");  // no truth at 250 s: errors empty
}

}  // namespace
