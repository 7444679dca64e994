// Cross-architecture check: the same solves, printed to the last bit on each machine, then
// compared within stated tolerances (make test-arm: the aarch64 build under qemu against
// the x86-64 build; docs/firmware.md says why the tolerances are what they are).
//
//   ut_arch_dump                  prints every number of a fixed set of solves, one per line
//   ut_arch_dump --compare A B    compares two such outputs; exit 0 when they agree
//
// The solves: the noise-free synthetic scenes of tests/solve (four lateral offsets, 14
// satellites, reflections and blocked signals) in every mode and in five configurations,
// and a 40-epoch drive through one solver (learned C/N0 reference and persistence on).
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "solve/synthetic.hpp"
#include "urbantrench/ut.h"

namespace {

// Tolerance classes, by the kind letter of each line (measured differences between x86-64
// and aarch64 in docs/firmware.md; every tolerance is far below what the number means):
//   i  integer (status, use, counts, iterations, exclusions): equal
//   e  metres (ECEF, height, clocks, extra paths): |a - b| <= 1e-6 m
//   g  latitude or longitude (deg): |a - b| <= 1e-11 deg (1 micrometre)
//   p  protection levels (m): |a - b| <= 2e-3 m + 1e-5 |a|, as the level's root finder stops
//      within max(1 mm, 1e-6 of its bracket) above the root (sdk/integrity/monitor.cpp)
//   x  the rest (covariances, probabilities, test statistics, log-likelihoods, angles):
//      |a - b| <= 1e-6 (1 + |a|)
// NaN equals NaN; infinities must match.
struct Tol {
    char kind;
    double abs_tol, rel_tol;
};
constexpr Tol kTols[] = {{'e', 1e-6, 0.0}, {'g', 1e-11, 0.0}, {'p', 2e-3, 1e-5}, {'x', 1e-6, 1e-6}};
constexpr int kNumTols = sizeof kTols / sizeof kTols[0];

void put_i(const std::string &name, long long v) {
    std::printf("%s i %lld\n", name.c_str(), v);
}
void put_d(const std::string &name, char kind, double v) {
    std::printf("%s %c %.17g\n", name.c_str(), kind, v);
}

void dump_result(const std::string &p, const ut_result &r) {
    for (int m = 0; m < UT_NUM_MODES; ++m) {
        const ut_solution &s = r.solutions[m];
        const std::string q = p + ".m" + std::to_string(m) + ".";
        put_i(q + "status", s.status);
        if (s.status != UT_OK) continue;
        for (int k = 0; k < 3; ++k) put_d(q + "ecef" + std::to_string(k), 'e', s.ecef_m[k]);
        put_d(q + "lat", 'g', s.lat_deg);
        put_d(q + "lon", 'g', s.lon_deg);
        put_d(q + "h", 'e', s.height_m);
        for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 3; ++b) put_d(q + "cov_enu" + std::to_string(a) + std::to_string(b), 'x', s.cov_enu_m2[a][b]);
        for (int c = 0; c < UT_NUM_CONSTELLATIONS; ++c) put_d(q + "clock" + std::to_string(c), 'e', s.clock_m[c]);
        put_i(q + "num_used", s.num_used);
        put_i(q + "iterations", s.iterations);
        put_d(q + "hpl", 'p', s.hpl_m);
        put_d(q + "vpl", 'p', s.vpl_m);
        put_d(q + "utpl_3d", 'p', s.utpl_3d_m);
        put_d(q + "utpl_h", 'p', s.utpl_h_m);
        put_d(q + "utpl_v", 'p', s.utpl_v_m);
        put_d(q + "log_likelihood", 'x', s.log_likelihood);
        put_d(q + "hpl_classic", 'x', s.hpl_classic_m);
        put_d(q + "vpl_classic", 'x', s.vpl_classic_m);
        const ut_integrity &g = s.integrity;
        put_i(q + "test_run", g.test_run);
        put_i(q + "test_passed", g.test_passed);
        put_i(q + "dof", g.dof);
        put_i(q + "num_excluded", g.num_excluded);
        put_d(q + "test_statistic", 'x', g.test_statistic);
        put_d(q + "test_threshold", 'x', g.test_threshold);
        put_d(q + "variance_factor", 'x', g.variance_factor);
        put_i(q + "num_fault_modes", g.num_fault_modes);
        put_i(q + "separation_detected", g.separation_detected);
        put_d(q + "p_unmonitored", 'x', g.p_unmonitored);
    }
    put_i(p + ".has_street", r.has_street);
    put_i(p + ".report_mode", r.report_mode);
    put_i(p + ".hypotheses", static_cast<long long>(r.hypotheses_evaluated));
    put_d(p + ".mass_dropped", 'x', r.probability_mass_dropped);
    for (size_t i = 0; i < r.num_satellites; ++i) {
        const ut_sat_result &s = r.sats[i];
        const std::string q = p + ".s" + std::to_string(i) + ".";
        for (int m = 0; m < UT_NUM_MODES; ++m) put_i(q + "use" + std::to_string(m), s.use[m]);
        put_i(q + "path", s.classification.path);
        put_d(q + "az", 'x', s.azimuth_deg);
        put_d(q + "el", 'x', s.elevation_deg);
        put_d(q + "sigma", 'x', s.sigma_m);
        put_d(q + "class_extra", 'e', s.classification.extra_path_m);
        put_d(q + "p_los", 'x', s.prob_los);
        put_d(q + "p_one", 'x', s.prob_one_reflection);
        put_d(q + "p_two", 'x', s.prob_two_reflections);
        put_d(q + "p_blocked", 'x', s.prob_blocked);
        put_d(q + "extra", 'e', s.expected_extra_path_m);
        put_d(q + "extra_sigma", 'e', s.extra_path_sigma_m);
        put_d(q + "cn0_ref", 'x', s.cn0_los_reference_dbhz);
    }
}

ut_epoch g_epoch;
ut_result g_result;

int dump() {
    const double offsets[] = {0.0, 2.5, -3.0, 4.0};
    for (double offset : offsets) {
        ut_test::Scene sc;
        sc.lateral_offset_m = offset;
        const std::vector<ut_test::SynthSat> sky = ut_test::robust_sky(sc, 7, 3, 2, 2, true);
        ut_test::make_epoch(sc, sky, &g_epoch);
        for (int variant = 0; variant < 5; ++variant) {
            ut_solver_config c = ut_solver_config_default();
            c.antenna_height_m = sc.antenna_height_m;
            c.cn0_reference_learned = 0;
            if (variant == 1) c.mixture = UT_MIXTURE_ENUMERATION;
            if (variant == 2) c.state_decision = UT_DECISION_GEOMETRY;
            if (variant == 3) c.integrity_monitoring = 0;
            if (variant == 4) c.prob_form = UT_PROB_NORMAL_CDF, c.mixture = UT_MIXTURE_ENUMERATION;
            ut_solver *s = nullptr;
            if (ut_solver_create(&c, nullptr, &s) != UT_OK) return 1;
            char name[64];
            std::snprintf(name, sizeof name, "off%+.1f.v%d", offset, variant);
            put_i(std::string(name) + ".solve", ut_solve(s, &g_epoch, &g_result));
            dump_result(name, g_result);
            ut_solver_destroy(s);
        }
    }
    // A drive: one solver, 40 epochs at 5 Hz along the street, the lateral offset drifting,
    // so the learned C/N0 reference and the persistence carry state from epoch to epoch.
    ut_solver_config c = ut_solver_config_default();
    ut_solver *s = nullptr;
    if (ut_solver_create(&c, nullptr, &s) != UT_OK) return 1;
    for (int k = 0; k < 40; ++k) {
        ut_test::Scene sc;
        sc.lateral_offset_m = -2.0 + 0.1 * k;
        const std::vector<ut_test::SynthSat> sky = ut_test::robust_sky(sc, 7, 3, 2, 2, true);
        ut_test::make_epoch(sc, sky, &g_epoch);
        g_epoch.tow_s += 0.2 * k;
        char name[64];
        std::snprintf(name, sizeof name, "drive.e%02d", k);
        put_i(std::string(name) + ".solve", ut_solve(s, &g_epoch, &g_result));
        dump_result(name, g_result);
    }
    ut_solver_destroy(s);
    return 0;
}

struct Line {
    std::string name;
    char kind = 0;
    std::string text;
};

bool read_lines(const char *path, std::vector<Line> *out) {
    std::ifstream in(path);
    if (!in) return false;
    std::string l;
    while (std::getline(in, l)) {
        std::istringstream ss(l);
        Line x;
        std::string kind;
        if (!(ss >> x.name >> kind >> x.text) || kind.size() != 1) return false;
        x.kind = kind[0];
        out->push_back(x);
    }
    return !out->empty();
}

int compare(const char *pa, const char *pb) {
    std::vector<Line> a, b;
    if (!read_lines(pa, &a) || !read_lines(pb, &b)) {
        std::fprintf(stderr, "cannot read %s or %s (or one is empty)\n", pa, pb);
        return 2;
    }
    if (a.size() != b.size()) {
        std::fprintf(stderr, "%zu lines against %zu\n", a.size(), b.size());
        return 1;
    }
    long failed = 0, exact = 0, numbers = 0;
    double worst[kNumTols] = {};  // largest |a - b| / tolerance per class
    std::string worst_name[kNumTols];
    for (size_t i = 0; i < a.size(); ++i) {
        const Line &x = a[i], &y = b[i];
        if (x.name != y.name || x.kind != y.kind) {
            std::fprintf(stderr, "line %zu: %s against %s\n", i + 1, x.name.c_str(), y.name.c_str());
            return 1;
        }
        ++numbers;
        if (x.text == y.text) {
            ++exact;
            continue;
        }
        if (x.kind == 'i') {
            std::printf("DIFFER %s: %s against %s\n", x.name.c_str(), x.text.c_str(), y.text.c_str());
            ++failed;
            continue;
        }
        const double u = std::strtod(x.text.c_str(), nullptr), v = std::strtod(y.text.c_str(), nullptr);
        int t = 0;
        while (kTols[t].kind != x.kind && t < kNumTols - 1) ++t;
        const double tol = kTols[t].abs_tol + kTols[t].rel_tol * std::fabs(u);
        const double d = std::fabs(u - v);
        const bool ok = std::isfinite(u) && std::isfinite(v) && d <= tol;
        if (d / tol > worst[t]) worst[t] = d / tol, worst_name[t] = x.name;
        if (!ok) {
            std::printf("DIFFER %s: %s against %s (|d| %.3g, tolerance %.3g)\n", x.name.c_str(), x.text.c_str(),
                        y.text.c_str(), d, tol);
            ++failed;
        }
    }
    std::printf("%ld numbers, %ld identical to the last digit, %ld beyond tolerance\n", numbers, exact, failed);
    for (int t = 0; t < kNumTols; ++t)
        if (worst[t] > 0)
            std::printf("class %c: largest difference %.3g of its tolerance (%s)\n", kTols[t].kind, worst[t],
                        worst_name[t].c_str());
    std::printf("%ld passed, %ld failed\n", numbers - failed, failed);
    return failed == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char **argv) {
    if (argc == 4 && std::strcmp(argv[1], "--compare") == 0) return compare(argv[2], argv[3]);
    if (argc == 1) return dump();
    std::fprintf(stderr, "usage: %s [--compare A B]\n", argv[0]);
    return 2;
}
