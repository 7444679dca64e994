// ut_map_match / ut_map_candidates against an independent brute force over every
// segment, in the local East-North-Up tangent plane at each query point (via ECEF),
// and the same answers from two threads at once.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <thread>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "core/geodesy.hpp"
#include "map/map_bruteforce.hpp"
#include "map/map_test_util.hpp"
#include "urbantrench/ut.h"

namespace {

using ut_test::BruteArcResult;
using ut_test::BruteForce;
using ut_test::TestArc;

constexpr double kCentreLat = 60.17, kCentreLon = 24.94;
constexpr double kHalfExtentM = 1500.0;
constexpr double kMaxDistanceM = 50.0;
constexpr double kTieM = 1e-3;  // two arcs closer than this in score are a tie
constexpr double kDistanceTolM = 1e-2;
constexpr int kNumArcs = 300;
constexpr int kNumQueries = 10000;

struct Query {
    double lat_deg, lon_deg, heading_deg;
};

// A random map, opened by the SDK and known to the brute force.
struct Scene {
    ut_test::TempDir dir;
    std::vector<TestArc> arcs;
    ut_map *map = nullptr;
    std::unique_ptr<BruteForce> brute;
    double centre_lat_deg, centre_lon_deg, half_extent_m;

    Scene(int num_arcs, uint64_t seed, double lat_deg, double lon_deg, double half_m)
        : centre_lat_deg(lat_deg), centre_lon_deg(lon_deg), half_extent_m(half_m) {
        arcs = ut_test::random_arcs(num_arcs, seed, lat_deg, lon_deg, half_m);
        const std::string path = dir.file("random.gpkg");
        EXPECT_EQ(ut_test::write_test_map(path, arcs), "");
        EXPECT_EQ(ut_map_open(path.c_str(), &map), UT_OK);
        brute = std::make_unique<BruteForce>(arcs);
    }
    ~Scene() { ut_map_close(map); }

    // Uniform over the map's square plus a margin.
    std::vector<Query> uniform_queries(int n, uint64_t seed, bool with_heading) const {
        std::mt19937_64 rng(seed);
        std::uniform_real_distribution<double> pos(-half_extent_m - 100, half_extent_m + 100);
        std::uniform_real_distribution<double> heading(0, 360);
        std::vector<Query> q;
        for (int i = 0; i < n; ++i) {
            const double lat = centre_lat_deg + ut_test::north_deg(centre_lat_deg, pos(rng));
            q.push_back(
                {lat, centre_lon_deg + ut_test::east_deg(lat, pos(rng)), with_heading ? heading(rng) : NAN});
        }
        return q;
    }

    // Within 60 m of a random vertex: for sparse maps, where uniform points would miss.
    std::vector<Query> queries_near_vertices(int n, uint64_t seed) const {
        std::mt19937_64 rng(seed);
        std::uniform_real_distribution<double> off(-60, 60), heading(0, 360);
        std::uniform_int_distribution<size_t> pick(0, arcs.size() - 1);
        std::vector<Query> q;
        for (int i = 0; i < n; ++i) {
            const TestArc &a = arcs[pick(rng)];
            const auto &p = a.points[pick(rng) % a.points.size()];
            const double lat = p.lat_deg + ut_test::north_deg(p.lat_deg, off(rng));
            q.push_back({lat, p.lon_deg + ut_test::east_deg(lat, off(rng)), i % 2 ? heading(rng) : NAN});
        }
        return q;
    }

    // Checks one query; returns true when some arc was within reach.
    bool check(const Query &q, double reach_m = kMaxDistanceM) const {
        const std::vector<BruteArcResult> bf = brute->evaluate(q.lat_deg, q.lon_deg, q.heading_deg, reach_m);
        size_t best = bf.size();
        for (size_t i = 0; i < bf.size(); ++i) {
            if (bf[i].distance_m > reach_m) continue;
            if (best == bf.size() || bf[i].score < bf[best].score) best = i;
        }
        for (const auto &r : bf)
            if (r.on_edge) return false;
        ut_match m;
        const ut_status s = ut_map_match(map, q.lat_deg, q.lon_deg, q.heading_deg, reach_m, &m);
        if (best == bf.size()) {
            EXPECT_EQ(s, UT_ERR_MAP_NO_ARC_NEAR) << q.lat_deg << " " << q.lon_deg;
            return false;
        }
        EXPECT_EQ(s, UT_OK) << q.lat_deg << " " << q.lon_deg;
        if (s != UT_OK) return true;
        size_t got = bf.size();
        for (size_t i = 0; i < arcs.size(); ++i)
            if (arcs[i].arc_id == m.arc_id) got = i;
        EXPECT_LT(got, bf.size());
        if (got == bf.size()) return true;
        // The same arc, or a different one scoring within a millimetre of the best.
        EXPECT_NEAR(bf[got].score, bf[best].score, kTieM)
            << "sdk arc " << m.arc_id << " brute arc " << arcs[best].arc_id;
        EXPECT_NEAR(m.score, bf[got].score, kDistanceTolM);
        EXPECT_NEAR(m.distance_m, bf[got].scored_distance_m, kDistanceTolM);
        EXPECT_LE(m.distance_m, reach_m);
        EXPECT_EQ(std::fabs(m.lateral_offset_m), m.distance_m);
        if (std::isnan(q.heading_deg)) {
            EXPECT_NEAR(m.distance_m, bf[best].distance_m, kDistanceTolM);
            EXPECT_TRUE(std::isnan(m.heading_difference_deg));
        } else {
            EXPECT_GE(m.heading_difference_deg, 0.0);
            EXPECT_LE(m.heading_difference_deg, 90.0);
            EXPECT_NEAR(m.score,
                        m.distance_m + 20.0 * std::sin(m.heading_difference_deg * ut_test::kPi / 180), 1e-6);
        }
        if (got == best) {
            EXPECT_NEAR(m.along_track_m, bf[got].along_m, kDistanceTolM);
            if (!bf[got].at_vertex) {
                EXPECT_NEAR(m.lateral_offset_m, bf[got].lateral_m, kDistanceTolM);
                const double daz =
                    std::fabs(std::remainder(m.street_azimuth_deg - bf[got].azimuth_deg, 360.0));
                EXPECT_LT(daz, 0.01);
            }
        }
        EXPECT_GE(m.along_track_m, 0.0);
        EXPECT_LE(m.along_track_m, m.arc_length_m + 1e-9);
        EXPECT_GE(m.street_azimuth_deg, 0.0);
        EXPECT_LT(m.street_azimuth_deg, 360.0);
        return true;
    }
};

class MapBruteForce : public ::testing::Test {
  protected:
    static void SetUpTestSuite() {
        scene_ = new Scene(kNumArcs, 20261214, kCentreLat, kCentreLon, kHalfExtentM);
        map_ = scene_->map;
        arcs_ = &scene_->arcs;
        brute_ = scene_->brute.get();
    }
    static void TearDownTestSuite() { delete scene_; }
    static bool check(const Query &q) { return scene_->check(q); }
    static std::vector<Query> random_queries(int n, uint64_t seed, bool with_heading) {
        return scene_->uniform_queries(n, seed, with_heading);
    }

    static Scene *scene_;
    static const std::vector<TestArc> *arcs_;
    static ut_map *map_;
    static const BruteForce *brute_;
};

Scene *MapBruteForce::scene_ = nullptr;
const std::vector<TestArc> *MapBruteForce::arcs_ = nullptr;
ut_map *MapBruteForce::map_ = nullptr;
const BruteForce *MapBruteForce::brute_ = nullptr;

TEST_F(MapBruteForce, NearestArcAgreesWithBruteForce) {
    int matched = 0;
    for (const Query &q : random_queries(kNumQueries, 1, false)) matched += check(q) ? 1 : 0;
    // The map must be dense enough for the comparison to mean something, sparse enough for misses.
    EXPECT_GT(matched, kNumQueries / 4);
    EXPECT_LT(matched, kNumQueries);
}

TEST_F(MapBruteForce, BestScoreWithHeadingAgreesWithBruteForce) {
    int matched = 0;
    for (const Query &q : random_queries(kNumQueries, 2, true)) matched += check(q) ? 1 : 0;
    EXPECT_GT(matched, kNumQueries / 4);
}

TEST_F(MapBruteForce, CandidatesAreTheBestArcsInOrder) {
    constexpr size_t kCapacity = 6;
    const double reach_m = 150.0;
    for (const Query &q : random_queries(500, 3, true)) {
        const std::vector<BruteArcResult> bf = brute_->evaluate(q.lat_deg, q.lon_deg, q.heading_deg, reach_m);
        std::vector<double> scores;
        bool edge = false;
        for (const auto &r : bf) {
            edge = edge || r.on_edge;
            if (r.distance_m <= reach_m) scores.push_back(r.score);
        }
        if (edge) continue;
        std::sort(scores.begin(), scores.end());
        ut_match c[kCapacity];
        size_t n = 99;
        const ut_status s =
            ut_map_candidates(map_, q.lat_deg, q.lon_deg, q.heading_deg, reach_m, c, kCapacity, &n);
        if (scores.empty()) {
            EXPECT_EQ(s, UT_ERR_MAP_NO_ARC_NEAR);
            EXPECT_EQ(n, 0u);
            continue;
        }
        ASSERT_EQ(s, UT_OK);
        ASSERT_EQ(n, std::min(kCapacity, scores.size()));
        for (size_t i = 0; i < n; ++i) {
            EXPECT_NEAR(c[i].score, scores[i], kDistanceTolM) << i;
            if (i > 0) {
                EXPECT_LE(c[i - 1].score, c[i].score);
            }
            for (size_t j = 0; j < i; ++j) EXPECT_NE(c[i].arc_id, c[j].arc_id);
        }
        // The first candidate is what ut_map_match answers.
        ut_match m;
        ASSERT_EQ(ut_map_match(map_, q.lat_deg, q.lon_deg, q.heading_deg, reach_m, &m), UT_OK);
        EXPECT_EQ(std::memcmp(&m, &c[0], sizeof m), 0);
    }
}

TEST_F(MapBruteForce, TwoThreadsGetIdenticalAnswers) {
    std::vector<Query> queries = random_queries(kNumQueries, 4, false);
    const std::vector<Query> with_heading = random_queries(kNumQueries, 5, true);
    queries.insert(queries.end(), with_heading.begin(), with_heading.end());
    struct Answer {
        ut_status status;
        ut_match match;
    };
    auto run = [&](std::vector<Answer> *out) {
        out->resize(queries.size());
        for (size_t i = 0; i < queries.size(); ++i) {
            std::memset(&(*out)[i].match, 0, sizeof(ut_match));
            (*out)[i].status = ut_map_match(map_, queries[i].lat_deg, queries[i].lon_deg,
                                            queries[i].heading_deg, kMaxDistanceM, &(*out)[i].match);
        }
    };
    std::vector<Answer> reference, a, b;
    run(&reference);
    std::thread ta(run, &a), tb(run, &b);
    ta.join();
    tb.join();
    for (size_t i = 0; i < queries.size(); ++i) {
        ASSERT_EQ(a[i].status, reference[i].status) << i;
        ASSERT_EQ(b[i].status, reference[i].status) << i;
        ASSERT_EQ(std::memcmp(&a[i].match, &reference[i].match, sizeof(ut_match)), 0) << i;
        ASSERT_EQ(std::memcmp(&b[i].match, &reference[i].match, sizeof(ut_match)), 0) << i;
    }
}

// Over a 40 km square the tiles' frames are far from the map's centre: still millimetres.
TEST(MapBruteForceWide, CityOfFortyKilometres) {
    const Scene scene(400, 77, 60.2, 24.9, 20000.0);
    int matched = 0;
    for (const Query &q : scene.queries_near_vertices(3000, 8)) matched += scene.check(q) ? 1 : 0;
    EXPECT_GT(matched, 2000);
}

TEST(MapBruteForceWide, SouthernHemisphereAndHighLatitude) {
    for (const auto &[lat, lon] :
         {std::pair{-33.87, 151.21}, std::pair{69.65, 18.96}, std::pair{-0.01, -78.5}}) {
        const Scene scene(150, 31, lat, lon, 1000.0);
        int matched = 0;
        for (const Query &q : scene.queries_near_vertices(1500, 9)) matched += scene.check(q) ? 1 : 0;
        EXPECT_GT(matched, 1000) << lat;
    }
}

}  // namespace
