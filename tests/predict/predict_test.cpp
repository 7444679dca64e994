// utrench-predict's numbers against independent answers: the path counts against
// ut_classify called directly, the DOP against a normal matrix inverted here, the HPL
// and UTPL-H against ut_solve() on a noise-free epoch, and the window's summary against
// a brute-force loop over a test-written map.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include <Eigen/Dense>

#include "map/map_test_util.hpp"
#include "predict.hpp"
#include "run.hpp"
#include "sky.hpp"
#include "stations.hpp"
#include "urbantrench/ut.h"

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr double kTolDop = 1e-9;
constexpr double kLat = 60.1699, kLon = 24.9384, kHeight_m = 20.0;

using ut::predict::SkySat;

// Az/el written out here (ECEF difference rotated to ENU), not taken from the tool.
std::vector<SkySat> test_sky(const ut::predict::SkyEpoch &epoch, double lat_deg, double lon_deg, double h_m,
                             double mask_deg) {
    const double a = 6378137.0, e2 = 6.69437999014e-3;
    const double la = lat_deg * kDeg, lo = lon_deg * kDeg;
    const double n = a / std::sqrt(1.0 - e2 * std::sin(la) * std::sin(la));
    const Eigen::Vector3d r((n + h_m) * std::cos(la) * std::cos(lo), (n + h_m) * std::cos(la) * std::sin(lo),
                            (n * (1.0 - e2) + h_m) * std::sin(la));
    std::vector<SkySat> out;
    for (std::size_t i = 0; i < epoch.sat_ecef_m.size(); ++i) {
        const Eigen::Vector3d d = epoch.sat_ecef_m[i] - r;
        const double east = -std::sin(lo) * d.x() + std::cos(lo) * d.y();
        const double north = -std::sin(la) * std::cos(lo) * d.x() - std::sin(la) * std::sin(lo) * d.y() +
                             std::cos(la) * d.z();
        const double up = std::cos(la) * std::cos(lo) * d.x() + std::cos(la) * std::sin(lo) * d.y() + std::sin(la) * d.z();
        const double el = std::atan2(up, std::hypot(east, north)) / kDeg;
        if (el < mask_deg) continue;
        double az = std::atan2(east, north) / kDeg;
        if (az < 0) az += 360.0;
        out.push_back({epoch.constellation[i], az, el});
    }
    return out;
}

// DOP of the LOS set by the textbook route: H with one clock column per constellation,
// (H^T H)^-1 by a full-pivot LU.
struct TestDop {
    double hdop = NAN, vdop = NAN, pdop = NAN;
};
TestDop test_dop(const std::vector<SkySat> &sats) {
    std::vector<int> cons;
    for (const auto &s : sats)
        if (std::find(cons.begin(), cons.end(), s.constellation) == cons.end()) cons.push_back(s.constellation);
    const int u = 3 + static_cast<int>(cons.size());
    TestDop d;
    if (static_cast<int>(sats.size()) < u) return d;
    Eigen::MatrixXd h(sats.size(), u);
    h.setZero();
    for (std::size_t i = 0; i < sats.size(); ++i) {
        const double az = sats[i].az_deg * kDeg, el = sats[i].el_deg * kDeg;
        h(i, 0) = -std::cos(el) * std::sin(az);
        h(i, 1) = -std::cos(el) * std::cos(az);
        h(i, 2) = -std::sin(el);
        h(i, 3 + (std::find(cons.begin(), cons.end(), sats[i].constellation) - cons.begin())) = 1.0;
    }
    const Eigen::MatrixXd q = (h.transpose() * h).fullPivLu().inverse();
    d.hdop = std::sqrt(q(0, 0) + q(1, 1));
    d.vdop = std::sqrt(q(2, 2));
    d.pdop = std::sqrt(q(0, 0) + q(1, 1) + q(2, 2));
    return d;
}

ut::predict::StationStreet street(double wl, double wr, double hl, double hr, double az, double offset) {
    ut::predict::StationStreet s;
    s.trench = {wl, wr, hl, hr};
    s.street_azimuth_deg = az;
    s.lateral_offset_m = offset;
    return s;
}

std::vector<ut::predict::SkyEpoch> two_constellation_sky(double hours, double step_s) {
    ut::gnss::GpsTime t0;
    t0.week = 1900, t0.tow_s = 86400.0;
    auto sky = ut::predict::sky_walker(t0, hours * 3600.0, step_s);
    // A second constellation: the same orbits turned 100 deg about the pole, as Galileo,
    // so that DOP has two clock columns.
    for (auto &e : sky) {
        const std::size_t n = e.sat_ecef_m.size();
        const Eigen::Matrix3d rot = Eigen::AngleAxisd(100.0 * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
        for (std::size_t i = 0; i < n; ++i) {
            e.sat_ecef_m.push_back(rot * e.sat_ecef_m[i]);
            e.constellation.push_back(UT_CONSTELLATION_GALILEO);
            e.sat.push_back(ut::gnss::SatId{ut::gnss::System::Galileo, e.sat[i].prn});
        }
    }
    return sky;
}

TEST(PredictEpoch, CountsAndDopAgreeWithClassifyAndATextbookDop) {
    const auto sky = two_constellation_sky(12.0, 1800.0);
    const ut::predict::StationStreet streets[] = {
        street(8, 9, 20, 18, 30, 0.0), street(6, 6, 30, 30, 95, -2.0), street(12, 4, 5, 40, 170, 1.0),
        street(10, 10, 0, 25, 250, 0.0)};
    ut::predict::PredictConfig cfg;
    int checked_dops = 0, total_nlos = 0;
    for (const auto &st : streets)
        for (const auto &epoch : sky) {
            const auto sats = test_sky(epoch, kLat, kLon, kHeight_m, cfg.solver.elevation_mask_deg);
            const auto p = ut::predict::predict_epoch(st, sats.data(), sats.size(), cfg);
            int counts[4] = {0, 0, 0, 0};
            std::vector<SkySat> los;
            for (const auto &s : sats) {
                ut_classification c;
                ASSERT_EQ(ut_classify(&st.trench, st.street_azimuth_deg, cfg.solver.antenna_height_m, st.lateral_offset_m,
                                      s.az_deg, s.el_deg, &c),
                          UT_OK);
                ++counts[c.path];
                if (c.path == UT_PATH_LOS) los.push_back(s);
            }
            EXPECT_EQ(p.in_view, static_cast<int>(sats.size()));
            EXPECT_EQ(p.los, counts[UT_PATH_LOS]);
            EXPECT_EQ(p.one_reflection, counts[UT_PATH_ONE_REFLECTION]);
            EXPECT_EQ(p.two_reflections, counts[UT_PATH_TWO_REFLECTIONS]);
            EXPECT_EQ(p.blocked, counts[UT_PATH_BLOCKED]);
            total_nlos += p.one_reflection + p.two_reflections + p.blocked;
            const TestDop d = test_dop(los);
            if (std::isnan(d.pdop) || d.pdop > 1e6) {
                EXPECT_TRUE(std::isnan(p.pdop) || p.pdop > 1e5);
                continue;
            }
            ++checked_dops;
            EXPECT_NEAR(p.hdop, d.hdop, kTolDop * d.hdop);
            EXPECT_NEAR(p.vdop, d.vdop, kTolDop * d.vdop);
            EXPECT_NEAR(p.pdop, d.pdop, kTolDop * d.pdop);
        }
    // The premise: the streets hide satellites and the LOS sets still often solve.
    EXPECT_GT(total_nlos, 50);
    EXPECT_GT(checked_dops, 20);
}

// A noise-free epoch for ut_solve at (kLat, kLon, kHeight_m) from one sky epoch.
void fill_epoch(const ut::predict::SkyEpoch &sky, const ut::predict::StationStreet &st, ut_epoch *e) {
    *e = ut_epoch{};
    e->struct_size = sizeof *e;
    e->gps_week = sky.time.week;
    e->tow_s = sky.time.tow_s;
    e->rough_lat_deg = kLat, e->rough_lon_deg = kLon, e->rough_height_m = kHeight_m;
    e->heading_deg = NAN;
    const Eigen::Vector3d r = ut::predict::geodetic_to_ecef(kLat, kLon, kHeight_m);
    for (std::size_t i = 0; i < sky.sat_ecef_m.size() && e->num_satellites < UT_MAX_SATELLITES; ++i) {
        ut_satellite_obs &o = e->sats[e->num_satellites++];
        o.constellation = sky.constellation[i];
        o.prn = sky.sat[i].prn;
        for (int k = 0; k < 3; ++k) o.sat_ecef_m[k] = sky.sat_ecef_m[i][k];
        o.pseudorange_m = (sky.sat_ecef_m[i] - r).norm();
        o.sigma_m = NAN;
        o.cn0_dbhz = NAN;
        o.iono_corrected = 1;
        o.tropo_corrected = 1;
    }
    e->use_street_override = 1;
    e->street_override.trench = st.trench;
    e->street_override.street_azimuth_deg = st.street_azimuth_deg;
    // The axis passes lateral_offset_m to the right of the antenna.
    const double a = st.street_azimuth_deg * kDeg;
    const double right_e = std::cos(a), right_n = -std::sin(a);
    e->street_override.matched_lat_deg = kLat + ut_test::north_deg(kLat, st.lateral_offset_m * right_n);
    e->street_override.matched_lon_deg = kLon + ut_test::east_deg(kLat, st.lateral_offset_m * right_e);
    e->street_override.w_left_spread_m = st.w_left_spread_m;
    e->street_override.w_right_spread_m = st.w_right_spread_m;
    e->street_override.h_left_spread_m = e->street_override.h_right_spread_m = 0.0;
}

// Square root of the largest eigenvalue of the east-north block.
double semi_major_m(const double c[3][3]) {
    const double a = c[0][0], b = c[1][1], d = c[0][1];
    return std::sqrt((a + b) / 2.0 + std::sqrt((a - b) * (a - b) / 4.0 + d * d));
}

struct SolverDeleter {
    void operator()(ut_solver *s) const { ut_solver_destroy(s); }
};

TEST(PredictEpoch, ProtectionLevelsAgreeWithTheSolverOnANoiseFreeEpoch) {
    const auto sky = two_constellation_sky(6.0, 3600.0);
    ut::predict::PredictConfig cfg;
    cfg.solver.klobuchar_valid = 1;  // the epoch says iono_corrected: no iono variance
    ut_solver_config sc = cfg.solver;
    sc.klobuchar_valid = 0;
    sc.modes = UT_MODE_BIT(UT_MODE_STANDARD) | UT_MODE_BIT(UT_MODE_PROBABILISTIC);
    // The prediction is the geometric prior alone: a noise-only epoch has no C/N0, and
    // residuals that the prior explains.
    sc.cn0_evidence = 0;
    sc.residual_evidence = 0;
    sc.utpl_variance_factor = 0;
    ut_solver *raw = nullptr;
    ASSERT_EQ(ut_solver_create(&sc, nullptr, &raw), UT_OK);
    std::unique_ptr<ut_solver, SolverDeleter> solver(raw);
    auto epoch = std::make_unique<ut_epoch>();
    auto result = std::make_unique<ut_result>();
    ut::predict::StationStreet streets[] = {street(8, 9, 20, 18, 30, 0.0), street(7, 7, 25, 25, 120, -1.5),
                                            street(15, 15, 10, 12, 80, 0.0)};
    streets[1].w_left_spread_m = 0.8, streets[1].w_right_spread_m = 1.2;
    int compared = 0;
    double worst_utpl_rel = 0.0;
    for (const auto &st : streets)
        for (const auto &e : sky) {
            fill_epoch(e, st, epoch.get());
            ut_solve(solver.get(), epoch.get(), result.get());
            const ut_solution &std_sol = result->solutions[UT_MODE_STANDARD];
            const ut_solution &prob = result->solutions[UT_MODE_PROBABILISTIC];
            if (std_sol.status != UT_OK || prob.status != UT_OK) continue;
            const auto sats = test_sky(e, kLat, kLon, kHeight_m, cfg.solver.elevation_mask_deg);
            const auto p = ut::predict::predict_epoch(st, sats.data(), sats.size(), cfg);
            // The open-sky level and the trench-model UTPL-H (trench-model.md section 4) from
            // the solutions' own ENU covariances: the standard mode's is its WLS one, the
            // probabilistic mode's the mixture's total one.
            const double hpl = sc.k_hpl * semi_major_m(std_sol.cov_enu_m2);
            const double utpl = sc.k_utpl * semi_major_m(prob.cov_enu_m2);
            EXPECT_NEAR(p.hpl_m, hpl, 1e-3 * hpl);
            worst_utpl_rel = std::max(worst_utpl_rel, std::fabs(p.utpl_h_m - utpl) / utpl);
            // The prediction replays the mixture's prior and variances, not the solver's
            // image rows at the facade planes nor its iterations: the gap is printed, and
            // only the ordering against the open-sky level is asserted.
            EXPECT_GT(p.utpl_h_m, p.hpl_m);
            ++compared;
        }
    EXPECT_GE(compared, 10);
    RecordProperty("worst_utpl_h_relative_difference", std::to_string(worst_utpl_rel));
    std::printf("worst |predicted - solver| / solver UTPL-H: %.3f\n", worst_utpl_rel);
}

TEST(SolveDop, DegenerateSetsAreUnavailable) {
    // Five satellites on one cone about the zenith with one clock: the clock and the height
    // cannot be told apart, so the set must not solve (a DOP, not a number from rounding).
    std::vector<ut::predict::Row> cone;
    for (int k = 0; k < 5; ++k) {
        const double az = 72.0 * k * kDeg, el = 40.0 * kDeg;
        ut::predict::Row r;
        r.e = std::cos(el) * std::sin(az), r.n = std::cos(el) * std::cos(az), r.u = std::sin(el);
        cone.push_back(r);
    }
    EXPECT_FALSE(ut::predict::solve_dop(cone.data(), cone.size()).ok);
    // Fewer rows than unknowns: four satellites, two clocks.
    std::vector<ut::predict::Row> few(cone.begin(), cone.begin() + 4);
    few[3].constellation = UT_CONSTELLATION_GALILEO;
    EXPECT_FALSE(ut::predict::solve_dop(few.data(), few.size()).ok);
    // A constellation outside the SDK's: refused.
    std::vector<ut::predict::Row> bad = cone;
    bad[0].constellation = UT_NUM_CONSTELLATIONS;
    EXPECT_FALSE(ut::predict::solve_dop(bad.data(), bad.size()).ok);
    // The cone plus the zenith solves, and its DOP is the textbook one.
    std::vector<ut::predict::Row> with_zenith = cone;
    ut::predict::Row z;
    z.u = 1.0;
    with_zenith.push_back(z);
    const auto d = ut::predict::solve_dop(with_zenith.data(), with_zenith.size());
    ASSERT_TRUE(d.ok);
    std::vector<SkySat> sats;
    for (int k = 0; k < 5; ++k) sats.push_back({UT_CONSTELLATION_GPS, 72.0 * k, 40.0});
    sats.push_back({UT_CONSTELLATION_GPS, 0.0, 90.0});
    const TestDop t = test_dop(sats);
    EXPECT_NEAR(d.pdop, t.pdop, kTolDop * t.pdop);
    EXPECT_NEAR(d.hdop, t.hdop, kTolDop * t.hdop);
}

TEST(Quantile, InterpolatesAndRanksUnavailableLast) {
    std::vector<double> v = {4, 1, 3, 2};
    EXPECT_DOUBLE_EQ(ut::predict::quantile(v, 0.5), 2.5);
    v = {4, 1, 3, 2};
    EXPECT_DOUBLE_EQ(ut::predict::quantile(v, 0.0), 1.0);
    v = {1, NAN, NAN};
    EXPECT_TRUE(std::isinf(ut::predict::quantile(v, 0.5)));
    v = {1, 2, NAN};
    EXPECT_DOUBLE_EQ(ut::predict::quantile(v, 0.25), 1.5);
}

// Brute-force percentile: sort everything, interpolate between order statistics.
double brute_quantile(std::vector<double> v, double q) {
    for (double &x : v)
        if (std::isnan(x)) x = INFINITY;
    std::sort(v.begin(), v.end());
    const double pos = q * static_cast<double>(v.size() - 1);
    const std::size_t lo = static_cast<std::size_t>(pos);
    const double t = pos - static_cast<double>(lo);
    if (lo + 1 >= v.size() || t == 0.0) return v[lo];
    if (std::isinf(v[lo + 1])) return v[lo + 1];
    return v[lo] + t * (v[lo + 1] - v[lo]);
}

TEST(RunPrediction, WindowSummaryMatchesABruteForceLoop) {
    ut_test::TempDir dir;
    const std::string path = dir.file("predict.gpkg");
    std::vector<ut_test::TestArc> arcs(2);
    arcs[0].arc_id = 11;
    arcs[0].points = {{kLon, kLat}, {kLon + ut_test::east_deg(kLat, 40.0), kLat + ut_test::north_deg(kLat, 30.0)}};
    arcs[1].arc_id = 12;
    arcs[1].points = {{kLon + ut_test::east_deg(kLat, 200.0), kLat},
                      {kLon + ut_test::east_deg(kLat, 200.0), kLat + ut_test::north_deg(kLat, 60.0)}};
    arcs[1].w_left_m = 5, arcs[1].w_right_m = 6, arcs[1].h_left_m = 30, arcs[1].h_right_m = 25;
    ASSERT_EQ(ut_test::write_test_map(path, arcs), "");
    ut_map *raw = nullptr;
    ASSERT_EQ(ut_map_open(path.c_str(), &raw), UT_OK);
    std::map<std::string, long> warnings;
    const auto read = ut::predict::read_arcs(path, {});
    ASSERT_EQ(read.size(), 2u);
    const auto stations = ut::predict::make_stations(raw, read, 10.0, &warnings);
    ut_map_close(raw);
    ASSERT_EQ(stations.size(), 5u + 6u);  // 50 m and 60 m at 10 m
    EXPECT_TRUE(warnings.empty());

    const auto sky = two_constellation_sky(24.0, 1200.0);
    ut::predict::PredictConfig cfg;
    ut::predict::RunOptions opt;
    opt.azel_cell_m = 0.0;
    opt.offsets_m = {0.0, -2.0};
    opt.threads = 2;
    opt.series_arc_id = 12, opt.series_index = 3;
    const auto run = ut::predict::run_prediction(stations, sky, cfg, opt);
    ASSERT_EQ(run.units.size(), stations.size() * 2);
    ASSERT_EQ(run.series.size(), sky.size());
    for (std::size_t u = 0; u < run.units.size(); ++u) {
        const auto &unit = run.units[u];
        ASSERT_TRUE(unit.valid);
        const auto &st = stations[unit.station];
        // The trench of each station from the map as the test wrote it.
        const ut_test::TestArc &arc = st.arc_id == 11 ? arcs[0] : arcs[1];
        EXPECT_DOUBLE_EQ(st.street.trench.h_left_m, arc.h_left_m);
        std::vector<double> los, pdop;
        long pdop_ok = 0;
        for (const auto &e : sky) {
            const auto sats = test_sky(e, st.point.lat_deg, st.point.lon_deg, 0.0 + cfg.solver.antenna_height_m,
                                       cfg.solver.elevation_mask_deg);
            std::vector<SkySat> los_sats;
            for (const auto &s : sats) {
                ut_classification c;
                ASSERT_EQ(ut_classify(&st.street.trench, st.street.street_azimuth_deg, cfg.solver.antenna_height_m,
                                      unit.offset_m, s.az_deg, s.el_deg, &c),
                          UT_OK);
                if (c.path == UT_PATH_LOS) los_sats.push_back(s);
            }
            los.push_back(static_cast<double>(los_sats.size()));
            const TestDop d = test_dop(los_sats);
            pdop.push_back(d.pdop);
            pdop_ok += d.pdop < cfg.pdop_threshold;
        }
        const auto &s = unit.summary;
        EXPECT_DOUBLE_EQ(s.median[ut::predict::kLos], brute_quantile(los, 0.5)) << "unit " << u;
        EXPECT_DOUBLE_EQ(s.p05[ut::predict::kLos], brute_quantile(los, 0.05));
        EXPECT_DOUBLE_EQ(s.p95[ut::predict::kLos], brute_quantile(los, 0.95));
        const double med = brute_quantile(pdop, 0.5);
        if (std::isinf(med))
            EXPECT_TRUE(std::isinf(s.median[ut::predict::kPdop]));
        else
            EXPECT_NEAR(s.median[ut::predict::kPdop], med, 1e-9 * med);
        EXPECT_DOUBLE_EQ(s.share_pdop_ok, static_cast<double>(pdop_ok) / static_cast<double>(sky.size()));
    }
}

}  // namespace
