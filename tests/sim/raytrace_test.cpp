// The simulator's ray tracer against answers worked out by hand: a long straight street
// between two facades (closed-form trench values computed here from the scene), a gap,
// a low building, a blocked satellite, and the grid against a brute-force loop.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <random>

#include "raytrace.hpp"
#include "scene.hpp"

namespace {

using ut::sim::Building;
using ut::sim::SatelliteRays;
using ut::sim::Scene;
using ut::sim::TraceOptions;

constexpr double kPi = 3.14159265358979323846;
constexpr double kTolExtraPathM = 1e-6;

Building box(double x0, double y0, double x1, double y1, double h) {
    Building b;
    b.rings.push_back({{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}});
    b.height_m = h;
    return b;
}

Eigen::Vector3d sky(double az_deg, double el_deg) {
    const double az = az_deg * kPi / 180.0, el = el_deg * kPi / 180.0;
    return {std::cos(el) * std::sin(az), std::cos(el) * std::cos(az), std::sin(el)};
}

SatelliteRays trace(const Scene &scene, const Eigen::Vector3d &antenna, const Eigen::Vector3d &u,
                    int max_bounces = 2) {
    TraceOptions opt;
    opt.max_bounces = max_bounces;
    std::vector<int> visible;
    ut::sim::visible_facades(scene, antenna, opt, &visible);
    SatelliteRays rays;
    ut::sim::trace_satellite(scene, antenna, visible, u, opt, &rays);
    return rays;
}

// A north-south street, 2 km of facades on each side: west facade at x = -w_west,
// east facade at x = +w_east.
struct Street {
    double w_west, w_east, h_west, h_east;
    Scene scene() const {
        return Scene({box(-w_west - 25.0, -1000.0, -w_west, 1000.0, h_west),
                      box(w_east, -1000.0, w_east + 25.0, 1000.0, h_east)});
    }
};

TEST(SimRaytrace, LongStreetMatchesClosedFormTrench) {
    const Street street{9.0, 12.0, 24.0, 18.0};
    const Scene scene = street.scene();
    const double antenna_h = 1.5, lateral_x = -1.2;  // 1.2 m toward the west facade
    const Eigen::Vector3d antenna(lateral_x, 0.0, antenna_h);
    int checked_los = 0, checked_one = 0, checked_two = 0, checked_blocked = 0;
    for (double az = 15.0; az < 360.0; az += 10.0) {
        for (double el = 5.0; el < 85.0; el += 3.0) {
            const double a = std::abs(std::sin(az * kPi / 180.0));
            if (a < 0.25) continue;  // along-street paths would run off the 2 km facades
            const bool sat_east = std::sin(az * kPi / 180.0) > 0.0;
            // Satellite-side facade s, opposite o, seen from the antenna.
            const double ws = sat_east ? street.w_east - lateral_x : street.w_west + lateral_x;
            const double wo = sat_east ? street.w_west + lateral_x : street.w_east - lateral_x;
            const double hs = (sat_east ? street.h_east : street.h_west) - antenna_h;
            const double ho = (sat_east ? street.h_west : street.h_east) - antenna_h;
            const double t = std::tan(el * kPi / 180.0) / a;
            const double cos_el = std::cos(el * kPi / 180.0);
            // Skip grazing cases where a roof edge is within a millimetre of the ray.
            auto near = [](double x, double y) { return std::abs(x - y) < 1e-3; };
            if (near(ws * t, hs) || near((2 * wo + ws) * t, hs) || near(wo * t, ho) ||
                near((3 * ws + 2 * wo) * t, hs) || near((2 * ws + wo) * t, ho))
                continue;
            const bool los = ws * t >= hs;
            const bool one = (2 * wo + ws) * t >= hs && wo * t <= ho;
            const bool two = (3 * ws + 2 * wo) * t >= hs && (2 * ws + wo) * t <= ho && ws * t <= hs;

            const SatelliteRays rays = trace(scene, antenna, sky(az, el));
            SCOPED_TRACE("az " + std::to_string(az) + " el " + std::to_string(el));
            EXPECT_EQ(rays.direct_visible, los);
            int ones = 0, twos = 0;
            for (const auto &p : rays.reflections) {
                if (p.bounces == 1) {
                    ++ones;
                    EXPECT_NEAR(p.extra_m, 2.0 * wo * cos_el * a, kTolExtraPathM);
                } else if (p.bounces == 2) {
                    ++twos;
                    EXPECT_NEAR(p.extra_m, 2.0 * (wo + ws) * cos_el * a, kTolExtraPathM);
                }
            }
            EXPECT_EQ(ones, one ? 1 : 0);
            EXPECT_EQ(twos, two ? 1 : 0);
            checked_los += los;
            checked_one += one;
            checked_two += two;
            checked_blocked += !los && !one && !two;
        }
    }
    // The sweep must have exercised every state, or it proves nothing.
    EXPECT_GT(checked_los, 20);
    EXPECT_GT(checked_one, 20);
    EXPECT_GT(checked_two, 5);
    EXPECT_GT(checked_blocked, 20);
}

TEST(SimRaytrace, ThreeBounceExtraPathInSymmetricStreet) {
    // Centreline of a symmetric street: the k-bounce path's extra length is 2 k W cos(el) a
    // (unfolded, each bounce adds one street width of perpendicular travel).
    const Street street{10.0, 10.0, 60.0, 60.0};
    const Scene scene = street.scene();
    const Eigen::Vector3d antenna(0.0, 0.0, 1.5);
    const double az = 90.0, el = 40.0;  // due east, a = 1
    const SatelliteRays rays = trace(scene, antenna, sky(az, el), 3);
    const double cos_el = std::cos(el * kPi / 180.0);
    // Unfolded heights: k bounces reach the satellite-side roof line after (2k+1) W.
    // 60 - 1.5 = 58.5 m; tan(40) = 0.839: (2k+1)*10*0.839 >= 58.5 -> k >= 3.
    EXPECT_FALSE(rays.direct_visible);
    bool found3 = false;
    for (const auto &p : rays.reflections) {
        EXPECT_GE(p.bounces, 3);
        if (p.bounces == 3) {
            found3 = true;
            EXPECT_NEAR(p.extra_m, 2.0 * 3.0 * 10.0 * cos_el, kTolExtraPathM);
        }
    }
    EXPECT_TRUE(found3);
}

TEST(SimRaytrace, GapBetweenBuildingsLetsSatelliteThrough) {
    // East side: two buildings with a 12 m gap around y = 0; satellite low in the east.
    Scene with_gap({box(-35.0, -1000.0, -10.0, 1000.0, 20.0), box(10.0, -1000.0, 35.0, -6.0, 20.0),
                    box(10.0, 6.0, 35.0, 1000.0, 20.0)});
    Scene closed({box(-35.0, -1000.0, -10.0, 1000.0, 20.0), box(10.0, -1000.0, 35.0, 1000.0, 20.0)});
    const Eigen::Vector3d antenna(0.0, 0.0, 1.5);
    const Eigen::Vector3d u = sky(90.0, 15.0);
    EXPECT_TRUE(trace(with_gap, antenna, u).direct_visible);
    EXPECT_FALSE(trace(closed, antenna, u).direct_visible);
    // Aimed north-east the ray meets the facade x = 10 at y = 10, on the solid part.
    EXPECT_FALSE(trace(with_gap, antenna, sky(45.0, 15.0)).direct_visible);
}

TEST(SimRaytrace, SatelliteOverLowBuildingIsLos) {
    const Eigen::Vector3d antenna(0.0, 0.0, 1.5);
    const Eigen::Vector3d u = sky(90.0, 20.0);  // rises 10 tan(20) = 3.64 m over 10 m
    EXPECT_TRUE(trace(Scene({box(10.0, -500.0, 30.0, 500.0, 5.0)}), antenna, u).direct_visible);
    // The same roof 0.2 m higher than the ray at the facade blocks it.
    const double ray_at_facade = 1.5 + 10.0 * std::tan(20.0 * kPi / 180.0);
    // ... but the ray rises further before the back edge; the near edge is what blocks.
    const SatelliteRays r = trace(Scene({box(10.0, -500.0, 30.0, 500.0, ray_at_facade + 0.2)}), antenna, u);
    EXPECT_FALSE(r.direct_visible);
    // Blocked by only 0.2 m: a diffracted path with a loss a few dB above 6 dB, tiny extra path.
    ASSERT_TRUE(r.has_diffraction);
    const double slant = 10.0 / std::cos(20.0 * kPi / 180.0);
    const double v = 0.2 * std::cos(20.0 * kPi / 180.0) * std::sqrt(2.0 / (0.190293672798 * slant));
    EXPECT_NEAR(r.diffraction.loss_db,
                6.9 + 20.0 * std::log10(std::sqrt((v - 0.1) * (v - 0.1) + 1) + v - 0.1), 1e-9);
    EXPECT_GT(r.diffraction.extra_m, 0.0);
    EXPECT_LT(r.diffraction.extra_m, 0.05);
}

TEST(SimRaytrace, TallBuildingBlocksAndNothingElseReflects) {
    // A single tall building to the east; nothing to the west to reflect from.
    const Scene scene({box(10.0, -500.0, 30.0, 500.0, 80.0)});
    const SatelliteRays r = trace(scene, Eigen::Vector3d(0.0, 0.0, 1.5), sky(90.0, 30.0));
    EXPECT_FALSE(r.direct_visible);
    EXPECT_TRUE(r.reflections.empty());
    // Deep shadow: 80 m roof, ray at 7.3 m: the knife-edge loss is far above any receiver.
    EXPECT_TRUE(!r.has_diffraction || r.diffraction.loss_db > 30.0);
}

TEST(SimRaytrace, MirrorPathCarriesTheFresnelPowerOfItsIncidence) {
    // One concrete wall 10 m east facing west, the satellite in the west at 30 deg: the
    // mirror path has extra 2 W cos el and meets the wall at theta_i = el from its normal,
    // so its hands carry |r_s +- r_p|^2 / 4 of the textbook coefficients at cos el (less
    // the roughness' 1 - S^2).
    const Scene scene({box(10.0, -500.0, 30.0, 500.0, 20.0)});
    const double el = 30.0 * kPi / 180.0;
    TraceOptions opt;
    std::vector<int> visible;
    const Eigen::Vector3d antenna(0.0, 0.0, 1.5);
    ut::sim::visible_facades(scene, antenna, opt, &visible);
    SatelliteRays r;
    ut::sim::trace_satellite(scene, antenna, visible, sky(270.0, 30.0), opt, &r);
    EXPECT_TRUE(r.direct_visible);
    ASSERT_EQ(r.reflections.size(), 1u);
    EXPECT_NEAR(r.reflections[0].extra_m, 2.0 * 10.0 * std::cos(el), 1e-6);
    const std::complex<double> eps = opt.material.permittivity(299792458.0 / opt.wavelength_m);
    const double c = std::cos(el), s2 = std::sin(el) * std::sin(el);
    const std::complex<double> rs = (c - std::sqrt(eps - s2)) / (c + std::sqrt(eps - s2));
    const std::complex<double> rp = (eps * c - std::sqrt(eps - s2)) / (eps * c + std::sqrt(eps - s2));
    const double keep = 1.0 - opt.scatter_s * opt.scatter_s;
    EXPECT_NEAR(r.reflections[0].rhcp, std::norm(rs + rp) / 4.0 * keep, 1e-12);
    EXPECT_NEAR(r.reflections[0].lhcp, std::norm(rs - rp) / 4.0 * keep, 1e-12);
    // A wall this steep to the wave turns most of it into the left hand.
    EXPECT_GT(r.reflections[0].lhcp, 3.0 * r.reflections[0].rhcp);
}

TEST(SimRaytrace, FresnelCoefficientsAtNormalGrazingAndBrewster) {
    // Textbook: at normal incidence r = (1 - n) / (1 + n) for s and -r for p; at grazing both
    // -1; r_p vanishes at Brewster's angle tan(theta_B) = n (lossless).
    const double n = 2.5;
    const std::complex<double> eps(n * n, 0.0);
    auto f = ut::sim::fresnel_coefficients(eps, 1.0);
    EXPECT_NEAR(f.s.real(), (1.0 - n) / (1.0 + n), 1e-12);
    EXPECT_NEAR(f.p.real(), -(1.0 - n) / (1.0 + n), 1e-12);
    f = ut::sim::fresnel_coefficients(eps, 0.0);
    EXPECT_NEAR(f.s.real(), -1.0, 1e-12);
    EXPECT_NEAR(f.p.real(), -1.0, 1e-12);
    const double theta_b = std::atan(n);
    f = ut::sim::fresnel_coefficients(eps, std::cos(theta_b));
    EXPECT_NEAR(std::abs(f.p), 0.0, 1e-12);
    // Circular: at normal incidence all of it changes hand, at grazing none does; a
    // conductor flips the hand at every angle with no loss.
    ut::sim::Material m;
    m.eps_a = n * n, m.sigma_c = 0.0;
    auto cr = ut::sim::circular_reflection(m, 1.57542e9, 1.0);
    EXPECT_NEAR(cr.co_power, 0.0, 1e-12);
    EXPECT_NEAR(cr.cross_power, std::pow((n - 1.0) / (n + 1.0), 2), 1e-12);
    cr = ut::sim::circular_reflection(m, 1.57542e9, 0.0);
    EXPECT_NEAR(cr.co_power, 1.0, 1e-12);
    EXPECT_NEAR(cr.cross_power, 0.0, 1e-12);
    ut::sim::Material metal;
    ASSERT_TRUE(ut::sim::Material::by_name("metal", &metal));
    for (double c : {0.1, 0.5, 0.9}) {
        cr = ut::sim::circular_reflection(metal, 1.57542e9, c);
        EXPECT_NEAR(cr.co_power, 0.0, 1e-12);
        EXPECT_NEAR(cr.cross_power, 1.0, 1e-12);
    }
    // ITU-R P.2040-1 concrete at L1: eps' 5.24, sigma = 0.0462 f^0.7822 (f GHz).
    ut::sim::Material concrete;
    ASSERT_TRUE(ut::sim::Material::by_name("concrete", &concrete));
    const auto e = concrete.permittivity(1.57542e9);
    EXPECT_NEAR(e.real(), 5.24, 1e-12);
    EXPECT_NEAR(e.imag(), -17.98 * 0.0462 * std::pow(1.57542, 0.7822) / 1.57542, 1e-9);
}

TEST(SimRaytrace, ScatterLobeNormalisationMatchesClosedFormAtNormalIncidence) {
    // At normal incidence psi is the angle from the normal: the integral over the
    // hemisphere of ((1 + cos psi) / 2)^a is 4 pi (1 - 2^-(a + 1)) / (a + 1).
    for (double a : {0.0, 1.0, 3.0, 6.0}) {
        const double expect = 4.0 * kPi * (1.0 - std::pow(2.0, -(a + 1.0))) / (a + 1.0);
        EXPECT_NEAR(ut::sim::scatter_lobe_norm_sr(a, 1.0), expect, 1e-3 * expect) << a;
    }
    // An isotropic lobe is 2 pi at any incidence.
    EXPECT_NEAR(ut::sim::scatter_lobe_norm_sr(0.0, 0.3), 2.0 * kPi, 1e-9);
}

TEST(SimRaytrace, DiffuseScatteringOfASmallFacadeIsTheBistaticRadarEquation) {
    // A 1 m x 1 m lit face (a post 1 m wide, its top 1 m above the antenna) 50 m east, the
    // satellite in the west at 30 deg, an isotropic lobe and a flat antenna: the facade
    // re-radiates S^2 cos(theta_i) dA of the power over 2 pi sr, so the path is
    // S^2 cos(el) / (2 pi r^2) below the direct wave, delayed by r + r cos(el).
    const Scene scene({box(50.0, -0.5, 51.0, 0.5, 2.5)});
    TraceOptions opt;
    opt.scatter_lobe = 0.0;
    opt.antenna_rolloff_db = 0.0;
    opt.scatter_patch_m = 1.0;
    opt.max_scatter_loss_db = 80.0;
    std::vector<int> visible;
    const Eigen::Vector3d antenna(0.0, 0.0, 1.5);
    ut::sim::visible_facades(scene, antenna, opt, &visible);
    SatelliteRays r;
    ut::sim::trace_satellite(scene, antenna, visible, sky(270.0, 30.0), opt, &r);
    ASSERT_EQ(r.scattered.size(), 1u);
    const double el = 30.0 * kPi / 180.0;
    const double dist = std::hypot(50.0, 0.5);  // to the patch centre, 0.5 m above the antenna
    const double power = opt.scatter_s * opt.scatter_s * std::cos(el) / (2.0 * kPi * dist * dist);
    EXPECT_NEAR(r.scattered[0].loss_db, -10.0 * std::log10(power), 1e-6);
    EXPECT_NEAR(r.scattered[0].extra_m, dist + 50.0 * std::cos(el) - 0.5 * std::sin(el), 1e-4);
    EXPECT_NEAR(r.scattered[0].rhcp, 0.5 * power, 1e-12);
    EXPECT_NEAR(r.scattered[0].lhcp, 0.5 * power, 1e-12);
    // With the satellite in the east the face is in shadow: nothing scatters from it.
    ut::sim::trace_satellite(scene, antenna, visible, sky(90.0, 30.0), opt, &r);
    EXPECT_TRUE(r.scattered.empty());
}

TEST(SimRaytrace, KnifeEdgeLossReferenceValues) {
    // ITU-R P.526: J(0) is 6 dB (grazing), J(-0.78) and below 0, large v about 13 + 20 log v.
    EXPECT_NEAR(ut::sim::knife_edge_loss_db(0.0), 6.03, 0.01);
    EXPECT_EQ(ut::sim::knife_edge_loss_db(-1.0), 0.0);
    EXPECT_NEAR(ut::sim::knife_edge_loss_db(10.0), 13.0 + 20.0 * std::log10(10.0), 0.2);
}

TEST(SimRaytrace, InsideBuildingByParity) {
    Building courtyard = box(0.0, 0.0, 40.0, 40.0, 15.0);
    courtyard.rings.push_back({{10.0, 10.0}, {10.0, 30.0}, {30.0, 30.0}, {30.0, 10.0}});
    const Scene scene({courtyard});
    EXPECT_TRUE(scene.inside_building({5.0, 20.0}));
    EXPECT_FALSE(scene.inside_building({20.0, 20.0}));  // in the courtyard
    EXPECT_FALSE(scene.inside_building({-5.0, 20.0}));
    // Courtyard walls face into the courtyard: a satellite high enough is seen from it.
    const SatelliteRays r = trace(scene, Eigen::Vector3d(20.0, 20.0, 1.5), sky(90.0, 60.0));
    EXPECT_TRUE(r.direct_visible);  // 10 tan 60 = 17.3 > 13.5
}

TEST(SimRaytrace, GridQueryAgreesWithBruteForce) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> pos(-300.0, 300.0), size(5.0, 40.0), height(3.0, 60.0);
    std::uniform_real_distribution<double> ang(0.0, 2.0 * kPi), el(0.02, 1.4);
    std::vector<Building> b;
    for (int i = 0; i < 150; ++i) {
        const double x = pos(rng), y = pos(rng), w = size(rng), d = size(rng), rot = ang(rng);
        Building bb;
        std::vector<Eigen::Vector2d> ring;
        for (auto c :
             {Eigen::Vector2d(0, 0), Eigen::Vector2d(w, 0), Eigen::Vector2d(w, d), Eigen::Vector2d(0, d)})
            ring.emplace_back(x + c.x() * std::cos(rot) - c.y() * std::sin(rot),
                              y + c.x() * std::sin(rot) + c.y() * std::cos(rot));
        bb.rings.push_back(ring);
        bb.height_m = height(rng);
        b.push_back(bb);
    }
    const Scene scene(b, 7.0);
    int blocked_count = 0;
    for (int k = 0; k < 3000; ++k) {
        const Eigen::Vector3d o(pos(rng), pos(rng), 1.5);
        const double a = ang(rng), e = el(rng);
        const Eigen::Vector2d d(std::sin(a), std::cos(a));
        const double slope = std::tan(e);
        bool brute = false;
        for (const auto &f : scene.facades()) {
            double s, w;
            if (ut::sim::ray_segment(o.head<2>(), d, f.a, f.b, &s, &w) && s > 0.0 &&
                o.z() + slope * s < f.height_m)
                brute = true;
        }
        EXPECT_EQ(scene.blocked(o, d, slope, 0.0, 1e9), brute) << k;
        blocked_count += brute;
    }
    EXPECT_GT(blocked_count, 300);
    EXPECT_LT(blocked_count, 2700);
}

}  // namespace
