// ut_map_open_region / ut_map_recentre / ut_map_region_get: a map of a box answers as the
// whole map wherever the box holds the search, says so elsewhere, loads exactly the arcs
// whose bounding box meets the box, and refuses bad boxes and damaged files by status.
//
// Independent answers: the whole map of the same file (itself checked against a brute
// force in map_bruteforce_test.cpp), compared byte for byte; the set of arcs that must be
// loaded, computed here from the arcs' own points; the distance to the box's edges in
// metres, computed here with the radii of curvature of map_test_util.hpp.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <random>
#include <set>

#include <gtest/gtest.h>

#include "map/map_bruteforce.hpp"
#include "solve/synthetic.hpp"
#include "map/map_handle.hpp"
#include "map/map_test_util.hpp"
#include "urbantrench/ut.h"

namespace {

using ut_test::MapOptions;
using ut_test::TestArc;

constexpr double kLat = 60.17, kLon = 24.94;

struct Box {
    double min_lat, min_lon, max_lat, max_lon;
};

// A box of half-sizes in metres around a point.
Box box_around(double lat, double lon, double half_north_m, double half_east_m) {
    const double dlat = ut_test::north_deg(lat, half_north_m), dlon = ut_test::east_deg(lat, half_east_m);
    return {lat - dlat, lon - dlon, lat + dlat, lon + dlon};
}

bool bbox_meets(const TestArc &a, const Box &b) {
    double lat_lo = 1e300, lat_hi = -1e300, lon_lo = 1e300, lon_hi = -1e300;
    for (const auto &p : a.points) {
        lat_lo = std::min(lat_lo, p.lat_deg);
        lat_hi = std::max(lat_hi, p.lat_deg);
        lon_lo = std::min(lon_lo, p.lon_deg);
        lon_hi = std::max(lon_hi, p.lon_deg);
    }
    return lat_hi >= b.min_lat && lat_lo <= b.max_lat && lon_hi >= b.min_lon && lon_lo <= b.max_lon;
}

// Signed distance in metres from a point to the nearest edge of the box, positive inside
// (along the meridian and the parallel, which is what the box's edges are).
double inside_by_m(const Box &b, double lat, double lon) {
    const double m_per_deg_lat = ut_test::meridian_radius_m(lat) * ut_test::kPi / 180.0;
    const double m_per_deg_lon = ut_test::normal_radius_m(lat) * std::cos(lat * ut_test::kPi / 180.0) * ut_test::kPi / 180.0;
    return std::min({(lat - b.min_lat) * m_per_deg_lat, (b.max_lat - lat) * m_per_deg_lat,
                     (lon - b.min_lon) * m_per_deg_lon, (b.max_lon - lon) * m_per_deg_lon});
}

std::set<int64_t> loaded_ids(const ut_map *map) {
    std::set<int64_t> ids;
    for (const ut::map::Arc &a : map->data.arcs) ids.insert(a.arc_id);
    return ids;
}

std::set<int64_t> expected_ids(const std::vector<TestArc> &arcs, const Box &b) {
    std::set<int64_t> ids;
    for (const TestArc &a : arcs)
        if (bbox_meets(a, b)) ids.insert(a.arc_id);
    return ids;
}

// 50,000 random arcs over 24 x 24 km around Helsinki (87 arcs per km²), with an R-tree;
// opened whole once for the suite.
class MapRegion : public ::testing::Test {
  protected:
    static void SetUpTestSuite() {
        dir_ = new ut_test::TempDir();
        arcs_ = new std::vector<TestArc>(ut_test::random_arcs(50000, 1313, kLat, kLon, 12000.0));
    }
    static void TearDownTestSuite() {
        ut_map_close(whole_);
        whole_ = nullptr;
        delete arcs_;
        delete path_;
        delete dir_;
    }

    // The 50,000-arc file, written on first use. GoogleTest discovery runs each test in a
    // process of its own (under qemu, writing it takes 20 s), so it is kept in the build
    // folder, named by the schema it was written with, and written under a temporary name
    // and renamed, so that tests running side by side never see half a file.
    static const std::string &city() {
        if (path_ != nullptr) return *path_;
#ifdef UT_MAP_TEST_CACHE_DIR
        const std::string folder = UT_MAP_TEST_CACHE_DIR;
#else
        const std::string folder = dir_->file("");
#endif
        const size_t schema = std::hash<std::string>()(ut_test::schema_sql());
        path_ = new std::string(folder + "/map_region_test_city_50000_1313_" + std::to_string(schema) + ".gpkg");
        if (!std::filesystem::exists(*path_)) {
            const std::string tmp = *path_ + ".tmp" + std::to_string(::getpid());
            MapOptions o;
            o.rtree = true;
            EXPECT_EQ(ut_test::write_test_map(tmp, *arcs_, o), "");
            std::filesystem::rename(tmp, *path_);
        }
        return *path_;
    }
    static const ut_map *whole() {
        if (whole_ == nullptr) {
            EXPECT_EQ(ut_map_open(city().c_str(), &whole_), UT_OK);
        }
        return whole_;
    }
    // 2,000 of the arcs, for the tests that need a file but not the large one.
    static std::string small_city() {
        const std::string path = dir_->file("small.gpkg");
        if (!std::filesystem::exists(path)) {
            MapOptions o;
            o.rtree = true;
            EXPECT_EQ(ut_test::write_test_map(path, {arcs_->begin(), arcs_->begin() + 2000}, o), "");
        }
        return path;
    }

    // Random queries over the box and 300 m around it: where the box holds the search
    // (with a margin for the SDK's conservative degree conversion) the answers must be the
    // whole map's byte for byte; where the search reaches past the box, UT_ERR_MAP_OUTSIDE_REGION.
    static void expect_same_answers(const ut_map *region, const Box &b, int queries, uint64_t seed,
                                    int *compared_out = nullptr) {
        std::mt19937_64 rng(seed);
        const Box around = {b.min_lat - ut_test::north_deg(kLat, 300), b.min_lon - ut_test::east_deg(kLat, 300),
                            b.max_lat + ut_test::north_deg(kLat, 300), b.max_lon + ut_test::east_deg(kLat, 300)};
        std::uniform_real_distribution<double> lat_d(around.min_lat, around.max_lat), lon_d(around.min_lon, around.max_lon);
        std::uniform_real_distribution<double> unit(0.0, 1.0);
        const double radii[] = {5.0, 30.0, 100.0, 250.0};
        int compared = 0, outside = 0;
        for (int i = 0; i < queries; ++i) {
            const double lat = lat_d(rng), lon = lon_d(rng);
            const double radius = radii[i % 4];
            const double heading = unit(rng) < 0.5 ? std::nan("") : 360.0 * unit(rng);
            ut_match w[8], r[8];
            std::memset(w, 0x5A, sizeof w);
            std::memset(r, 0x5A, sizeof r);
            size_t nw = 99, nr = 99;
            const ut_status sw = ut_map_candidates(whole(), lat, lon, heading, radius, w, 8, &nw);
            const ut_status sr = ut_map_candidates(region, lat, lon, heading, radius, r, 8, &nr);
            ut_match mw, mr;
            const ut_status smw = ut_map_match(whole(), lat, lon, heading, radius, &mw);
            const ut_status smr = ut_map_match(region, lat, lon, heading, radius, &mr);
            ASSERT_NE(sw, UT_ERR_MAP_OUTSIDE_REGION);
            const double inside_m = inside_by_m(b, lat, lon);
            SCOPED_TRACE(::testing::Message() << "query " << i << " at " << lat << ", " << lon << " radius " << radius
                                              << ", " << inside_m << " m inside the box");
            if (inside_m < radius) {  // the search disc itself leaves the box
                EXPECT_EQ(sr, UT_ERR_MAP_OUTSIDE_REGION);
                EXPECT_EQ(smr, UT_ERR_MAP_OUTSIDE_REGION);
                EXPECT_EQ(nr, 0u);
                ++outside;
                continue;
            }
            if (inside_m < radius * 1.01 + 5.0 && sr == UT_ERR_MAP_OUTSIDE_REGION) {
                EXPECT_EQ(smr, UT_ERR_MAP_OUTSIDE_REGION);
                continue;  // the SDK's margin: either answer is right here
            }
            ASSERT_EQ(sr, sw);
            ASSERT_EQ(smr, smw);
            ASSERT_EQ(nr, nw);
            EXPECT_EQ(std::memcmp(r, w, sizeof(ut_match) * nw), 0) << "candidates differ from the whole map's";
            if (smw == UT_OK) {
                EXPECT_EQ(std::memcmp(&mr, &mw, sizeof mw), 0) << "match differs from the whole map's";
            }
            if (sw == UT_OK) ++compared;
        }
        EXPECT_GT(outside, 0);  // the premise: the edge was exercised
        if (compared_out) *compared_out = compared;
    }

    static ut_test::TempDir *dir_;
    static std::vector<TestArc> *arcs_;
    static std::string *path_;
    static ut_map *whole_;
};

ut_test::TempDir *MapRegion::dir_ = nullptr;
std::vector<TestArc> *MapRegion::arcs_ = nullptr;
std::string *MapRegion::path_ = nullptr;
ut_map *MapRegion::whole_ = nullptr;

TEST_F(MapRegion, LoadsExactlyTheArcsWhoseBoxMeetsItsBoxAndAnswersAsTheWholeMap) {
    const Box boxes[] = {
        box_around(kLat, kLon, 1000, 1000),                                                // 2 km, the centre
        box_around(kLat + ut_test::north_deg(kLat, 5000), kLon - ut_test::east_deg(kLat, 7000), 700, 1500),
        box_around(kLat - ut_test::north_deg(kLat, 11500), kLon + ut_test::east_deg(kLat, 11500), 1500, 1500),  // over the map's corner
    };
    int k = 0;
    for (const Box &b : boxes) {
        SCOPED_TRACE(::testing::Message() << "box " << k);
        ut_map *region = nullptr;
        ASSERT_EQ(ut_map_open_region(city().c_str(), b.min_lat, b.min_lon, b.max_lat, b.max_lon, &region), UT_OK);
        const std::set<int64_t> expected = expected_ids(*arcs_, b);
        ASSERT_GT(expected.size(), 100u);
        EXPECT_EQ(loaded_ids(region), expected) << "arcs loaded differ from those whose bounding box meets the box";
        ut_map_info info{};
        ASSERT_EQ(ut_map_info_get(region, &info), UT_OK);
        EXPECT_EQ(info.num_arcs, static_cast<int64_t>(expected.size()));
        ut_map_region rg;
        std::memset(&rg, 0x77, sizeof rg);
        ASSERT_EQ(ut_map_region_get(region, &rg), UT_OK);
        EXPECT_EQ(rg.whole_map, 0);
        EXPECT_EQ(rg.min_lat_deg, b.min_lat);
        EXPECT_EQ(rg.min_lon_deg, b.min_lon);
        EXPECT_EQ(rg.max_lat_deg, b.max_lat);
        EXPECT_EQ(rg.max_lon_deg, b.max_lon);
        EXPECT_EQ(rg.reserved0, 0u);
        for (double v : rg.reserved) EXPECT_EQ(v, 0.0);
        ut_map_region whole_rg;
        ASSERT_EQ(ut_map_region_get(whole(), &whole_rg), UT_OK);
        EXPECT_GT(rg.memory_bytes, 0u);
        EXPECT_LT(rg.memory_bytes * 10, whole_rg.memory_bytes);
        int compared = 0;
        expect_same_answers(region, b, 1500, 77 + k, &compared);
        EXPECT_GT(compared, 300);
        ut_map_close(region);
        ++k;
    }
}

// The region's nearest arc is also the brute force's, over every arc that could be in reach.
TEST_F(MapRegion, NearestArcIsTheBruteForcesOverTheWholeMap) {
    const Box b = box_around(kLat, kLon, 1000, 1000);
    ut_map *region = nullptr;
    ASSERT_EQ(ut_map_open_region(city().c_str(), b.min_lat, b.min_lon, b.max_lat, b.max_lon, &region), UT_OK);
    // Every arc that can be within 100 m of a query, chosen by its points, not by the SDK.
    const Box near_box = box_around(kLat, kLon, 1000 + 150, 1000 + 150);
    std::vector<TestArc> near;
    for (const TestArc &t : *arcs_)
        if (bbox_meets(t, near_box)) near.push_back(t);
    const ut_test::BruteForce brute(near);
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> off(-800.0, 800.0);
    int found = 0;
    for (int i = 0; i < 150; ++i) {
        const double lat = kLat + ut_test::north_deg(kLat, off(rng)), lon = kLon + ut_test::east_deg(kLat, off(rng));
        ut_match m;
        const ut_status s = ut_map_match(region, lat, lon, std::nan(""), 100.0, &m);
        const std::vector<ut_test::BruteArcResult> bf = brute.evaluate(lat, lon, std::nan(""), 100.0);
        double best = HUGE_VAL;
        for (const auto &r : bf) best = std::min(best, r.distance_m);
        if (best > 100.0 - 1e-3) {
            EXPECT_EQ(s, best > 100.0 + 1e-3 ? UT_ERR_MAP_NO_ARC_NEAR : s);
            continue;
        }
        ASSERT_EQ(s, UT_OK);
        EXPECT_NEAR(m.distance_m, best, 1e-6);
        ++found;
    }
    EXPECT_GT(found, 100);
    ut_map_close(region);
}

TEST_F(MapRegion, WithoutAnRTreeReadsRowByRowToTheSameMap) {
    const std::vector<TestArc> arcs(arcs_->begin(), arcs_->begin() + 8000);
    const std::string plain = dir_->file("plain.gpkg");
    ASSERT_EQ(ut_test::write_test_map(plain, arcs), "");
    MapOptions o;
    o.rtree = true;
    const std::string indexed = dir_->file("indexed.gpkg");
    ASSERT_EQ(ut_test::write_test_map(indexed, arcs, o), "");
    const Box b = box_around(kLat, kLon, 1200, 900);
    ut_map *a = nullptr, *c = nullptr;
    ASSERT_EQ(ut_map_open_region(plain.c_str(), b.min_lat, b.min_lon, b.max_lat, b.max_lon, &a), UT_OK);
    ASSERT_EQ(ut_map_open_region(indexed.c_str(), b.min_lat, b.min_lon, b.max_lat, b.max_lon, &c), UT_OK);
    EXPECT_EQ(loaded_ids(a), expected_ids(arcs, b));
    EXPECT_EQ(loaded_ids(c), expected_ids(arcs, b));
    std::mt19937_64 rng(9);
    std::uniform_real_distribution<double> off(-800.0, 800.0);
    for (int i = 0; i < 300; ++i) {
        const double lat = kLat + ut_test::north_deg(kLat, off(rng) * 0.8), lon = kLon + ut_test::east_deg(kLat, off(rng));
        ut_match ma[4], mc[4];
        size_t na = 0, nc = 0;
        ASSERT_EQ(ut_map_candidates(a, lat, lon, 45.0, 60.0, ma, 4, &na), ut_map_candidates(c, lat, lon, 45.0, 60.0, mc, 4, &nc));
        ASSERT_EQ(na, nc);
        EXPECT_EQ(std::memcmp(ma, mc, na * sizeof(ut_match)), 0);
    }
    ut_map_close(a);
    ut_map_close(c);
}

TEST_F(MapRegion, RefusesBadArgumentsAndBoxesWithTheirStatus) {
    const Box b = box_around(kLat, kLon, 1000, 1000);
    const std::string small = small_city();
    const char *p = small.c_str();
    ut_map *small_whole = nullptr;
    ASSERT_EQ(ut_map_open(p, &small_whole), UT_OK);
    ut_map *m = reinterpret_cast<ut_map *>(this);
    auto open = [&](const char *path, double a, double o, double c, double d) {
        m = reinterpret_cast<ut_map *>(this);  // must be reset to NULL on failure
        const ut_status s = ut_map_open_region(path, a, o, c, d, &m);
        if (s != UT_OK) {
            EXPECT_EQ(m, nullptr);
        }
        ut_map_close(s == UT_OK ? m : nullptr);
        return s;
    };
    const double nan = std::nan(""), inf = HUGE_VAL;
    EXPECT_EQ(ut_map_open_region(p, b.min_lat, b.min_lon, b.max_lat, b.max_lon, nullptr), UT_ERR_NULL_ARGUMENT);
    EXPECT_EQ(open(nullptr, b.min_lat, b.min_lon, b.max_lat, b.max_lon), UT_ERR_NULL_ARGUMENT);
    EXPECT_EQ(open(p, nan, b.min_lon, b.max_lat, b.max_lon), UT_ERR_NOT_FINITE);
    EXPECT_EQ(open(p, b.min_lat, b.min_lon, b.max_lat, inf), UT_ERR_NOT_FINITE);
    EXPECT_EQ(open(p, b.min_lat, -inf, b.max_lat, b.max_lon), UT_ERR_NOT_FINITE);
    EXPECT_EQ(open(p, -90.5, b.min_lon, b.max_lat, b.max_lon), UT_ERR_LATITUDE_OUT_OF_RANGE);
    EXPECT_EQ(open(p, b.min_lat, b.min_lon, 91.0, b.max_lon), UT_ERR_LATITUDE_OUT_OF_RANGE);
    EXPECT_EQ(open(p, b.min_lat, -180.5, b.max_lat, b.max_lon), UT_ERR_REGION_INVALID);
    EXPECT_EQ(open(p, b.min_lat, b.min_lon, b.max_lat, 190.0), UT_ERR_REGION_INVALID);
    EXPECT_EQ(open(p, b.max_lat, b.min_lon, b.min_lat, b.max_lon), UT_ERR_REGION_INVALID);  // min > max
    EXPECT_EQ(open(p, b.min_lat, b.max_lon, b.max_lat, b.min_lon), UT_ERR_REGION_INVALID);
    EXPECT_EQ(open(p, b.min_lat, b.min_lon, b.min_lat, b.max_lon), UT_ERR_REGION_INVALID);  // no area
    EXPECT_EQ(open(p, b.min_lat, 170.0, b.max_lat, -170.0), UT_ERR_REGION_INVALID);         // over the antimeridian
    // The box is checked before the file is touched.
    EXPECT_EQ(open("/nonexistent/map.gpkg", b.max_lat, b.min_lon, b.min_lat, b.max_lon), UT_ERR_REGION_INVALID);
    EXPECT_EQ(open("/nonexistent/map.gpkg", b.min_lat, b.min_lon, b.max_lat, b.max_lon), UT_ERR_MAP_NOT_FOUND);
    EXPECT_EQ(open(dir_->file("").c_str(), b.min_lat, b.min_lon, b.max_lat, b.max_lon), UT_ERR_MAP_NOT_FOUND);
    // No arc in the box: an empty map is refused as ut_map_open refuses one.
    EXPECT_EQ(open(p, -10.0, -10.0, -9.0, -9.0), UT_ERR_MAP_EMPTY);
    // The whole world is a region too: every arc, and no edge within it.
    ut_map *world = nullptr;
    ASSERT_EQ(ut_map_open_region(p, -90, -180, 90, 180, &world), UT_OK);
    ut_map_info info;
    ASSERT_EQ(ut_map_info_get(world, &info), UT_OK);
    EXPECT_EQ(info.num_arcs, 2000);
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> off(-11000.0, 11000.0);
    for (int i = 0; i < 200; ++i) {
        const double lat = kLat + ut_test::north_deg(kLat, off(rng)), lon = kLon + ut_test::east_deg(kLat, off(rng));
        ut_match mw, mr;
        ASSERT_EQ(ut_map_match(world, lat, lon, 10.0, 400.0, &mr), ut_map_match(small_whole, lat, lon, 10.0, 400.0, &mw));
        EXPECT_EQ(std::memcmp(&mr, &mw, sizeof mw), 0);
    }
    ut_map_close(world);
    // Other files: the statuses of ut_map_open.
    const std::string text = dir_->file("text.gpkg");
    std::ofstream(text) << "not a database, not even close; a page of text long enough to be read as a header";
    EXPECT_EQ(open(text.c_str(), b.min_lat, b.min_lon, b.max_lat, b.max_lon), UT_ERR_MAP_NOT_GEOPACKAGE);
    MapOptions v2;
    v2.layout_major = "2";
    v2.rtree = true;
    const std::string future = dir_->file("future.gpkg");
    ASSERT_EQ(ut_test::write_test_map(future, {arcs_->begin(), arcs_->begin() + 10}, v2), "");
    EXPECT_EQ(open(future.c_str(), b.min_lat, b.min_lon, b.max_lat, b.max_lon), UT_ERR_MAP_VERSION);
    // The region get: NULL.
    ut_map_region rg;
    EXPECT_EQ(ut_map_region_get(nullptr, &rg), UT_ERR_NULL_ARGUMENT);
    EXPECT_EQ(ut_map_region_get(small_whole, nullptr), UT_ERR_NULL_ARGUMENT);
    // Statuses have their own names.
    EXPECT_STRNE(ut_status_str(UT_ERR_MAP_OUTSIDE_REGION), "unknown status");
    EXPECT_STRNE(ut_status_str(UT_ERR_REGION_INVALID), "unknown status");
    ut_map_close(small_whole);
}

// A whole map holds every arc: it reports the world and has no edge.
TEST_F(MapRegion, WholeMapsReportTheWorld) {
    ut_map *small_whole = nullptr;
    ASSERT_EQ(ut_map_open(small_city().c_str(), &small_whole), UT_OK);
    ut_map_region rg;
    ASSERT_EQ(ut_map_region_get(small_whole, &rg), UT_OK);
    EXPECT_EQ(rg.whole_map, 1);
    EXPECT_EQ(rg.min_lat_deg, -90.0);
    EXPECT_EQ(rg.min_lon_deg, -180.0);
    EXPECT_EQ(rg.max_lat_deg, 90.0);
    EXPECT_EQ(rg.max_lon_deg, 180.0);
    EXPECT_GT(rg.memory_bytes, 2000u * 100u);
    ut_map_close(small_whole);
    std::vector<ut_arc> arcs(1);
    const double line[] = {kLon, kLat, kLon + 0.001, kLat};
    arcs[0] = ut_arc{};
    arcs[0].arc_id = 1;
    arcs[0].trench = {9, 9, 20, 20};
    arcs[0].lon_lat_deg = line;
    arcs[0].num_vertices = 2;
    ut_map *m = nullptr;
    ASSERT_EQ(ut_map_from_arcs(arcs.data(), 1, &m), UT_OK);
    ASSERT_EQ(ut_map_region_get(m, &rg), UT_OK);
    EXPECT_EQ(rg.whole_map, 1);
    EXPECT_EQ(ut_map_recentre(m, 10.0, 10.0), UT_OK);  // nothing to do
    ut_match match;
    EXPECT_EQ(ut_map_match(m, kLat, kLon + 0.0005, std::nan(""), 30.0, &match), UT_OK);
    ut_map_close(m);
}

TEST_F(MapRegion, RecentreMovesTheBoxAndKeepsTheHandle) {
    const Box a = box_around(kLat, kLon, 1000, 1000);
    ut_map *region = nullptr;
    ASSERT_EQ(ut_map_open_region(city().c_str(), a.min_lat, a.min_lon, a.max_lat, a.max_lon, &region), UT_OK);
    const ut_map *handle = region;
    // Driving 3 km north-east: the old box no longer holds the fix.
    const double lat = kLat + ut_test::north_deg(kLat, 2500), lon = kLon + ut_test::east_deg(kLat, 1800);
    ut_match m;
    EXPECT_EQ(ut_map_match(region, lat, lon, std::nan(""), 30.0, &m), UT_ERR_MAP_OUTSIDE_REGION);
    ASSERT_EQ(ut_map_recentre(region, lat, lon), UT_OK);
    EXPECT_EQ(region, handle);
    ut_map_region rg;
    ASSERT_EQ(ut_map_region_get(region, &rg), UT_OK);
    EXPECT_NEAR(rg.max_lat_deg - rg.min_lat_deg, a.max_lat - a.min_lat, 1e-12);
    EXPECT_NEAR(rg.max_lon_deg - rg.min_lon_deg, a.max_lon - a.min_lon, 1e-12);
    EXPECT_NEAR(0.5 * (rg.min_lat_deg + rg.max_lat_deg), lat, 1e-12);
    EXPECT_NEAR(0.5 * (rg.min_lon_deg + rg.max_lon_deg), lon, 1e-12);
    const Box b = {rg.min_lat_deg, rg.min_lon_deg, rg.max_lat_deg, rg.max_lon_deg};
    EXPECT_EQ(loaded_ids(region), expected_ids(*arcs_, b));
    expect_same_answers(region, b, 600, 4242);
    // Bad arguments: nothing changes.
    EXPECT_EQ(ut_map_recentre(nullptr, lat, lon), UT_ERR_NULL_ARGUMENT);
    EXPECT_EQ(ut_map_recentre(region, std::nan(""), lon), UT_ERR_NOT_FINITE);
    EXPECT_EQ(ut_map_recentre(region, lat, HUGE_VAL), UT_ERR_NOT_FINITE);
    EXPECT_EQ(ut_map_recentre(region, 95.0, lon), UT_ERR_LATITUDE_OUT_OF_RANGE);
    // No arc around the new centre: refused, and the map still answers for its box.
    EXPECT_EQ(ut_map_recentre(region, -30.0, 100.0), UT_ERR_MAP_EMPTY);
    ut_map_region same;
    ASSERT_EQ(ut_map_region_get(region, &same), UT_OK);
    EXPECT_EQ(std::memcmp(&same, &rg, sizeof rg), 0);
    EXPECT_EQ(loaded_ids(region), expected_ids(*arcs_, b));
    // Near a pole and at the antimeridian the box is shifted back inside the world.
    ut_map *copy = nullptr;
    const std::string moved = dir_->file("moved.gpkg");
    std::filesystem::copy_file(city(), moved);
    ASSERT_EQ(ut_map_open_region(moved.c_str(), b.min_lat, b.min_lon, b.max_lat, b.max_lon, &copy), UT_OK);
    EXPECT_EQ(ut_map_recentre(copy, 90.0, 540.0), UT_ERR_MAP_EMPTY);
    // The file removed: refused, the map unchanged and still answering.
    ASSERT_EQ(::unlink(moved.c_str()), 0);
    EXPECT_EQ(ut_map_recentre(copy, kLat, kLon), UT_ERR_MAP_NOT_FOUND);
    EXPECT_EQ(loaded_ids(copy), expected_ids(*arcs_, b));
    ut_match m1, m2;
    EXPECT_EQ(ut_map_match(copy, lat, lon, std::nan(""), 30.0, &m1), ut_map_match(whole(), lat, lon, std::nan(""), 30.0, &m2));
    ut_map_close(copy);
    ut_map_close(region);
}

// Damaged R-trees and files: statuses or a map of what the rows say, never a crash.
TEST_F(MapRegion, DamagedRTreesAndFilesDoNotCrash) {
    const std::vector<TestArc> arcs(arcs_->begin(), arcs_->begin() + 2000);
    const Box b = box_around(kLat, kLon, 3000, 3000);
    const std::set<int64_t> expected = expected_ids(arcs, b);
    struct Case {
        const char *name;
        std::vector<std::string> sql;
        bool complete;  // the region must still hold every arc meeting the box
    };
    const Case cases[] = {
        {"entries for rows that do not exist", {"INSERT INTO rtree_ut_arcs_geom VALUES (900000, 24.9, 25.0, 60.1, 60.2)"}, true},
        {"wrong boxes", {"UPDATE rtree_ut_arcs_geom SET minx = minx + 1, maxx = maxx + 1 WHERE id % 3 = 0"}, false},
        {"an empty R-tree", {"DELETE FROM rtree_ut_arcs_geom"}, false},
        {"an R-tree that is a plain table",
         {"DROP TABLE rtree_ut_arcs_geom", "CREATE TABLE rtree_ut_arcs_geom (id INTEGER, what TEXT)"}, true},
        {"a damaged row inside the box", {"PRAGMA ignore_check_constraints = ON", "UPDATE ut_arcs SET w_left_m = -1 WHERE fid = 3"}, false},
        {"a damaged geometry inside the box", {"UPDATE ut_arcs SET geom = x'4750000100' WHERE fid = 5"}, false},
    };
    for (const Case &c : cases) {
        SCOPED_TRACE(c.name);
        MapOptions o;
        o.rtree = true;
        o.extra_sql = c.sql;
        const std::string path = dir_->file("damaged.gpkg");
        ASSERT_EQ(ut_test::write_test_map(path, arcs, o), "");
        ut_map *m = nullptr;
        const ut_status s = ut_map_open_region(path.c_str(), b.min_lat, b.min_lon, b.max_lat, b.max_lon, &m);
        EXPECT_TRUE(s == UT_OK || s == UT_ERR_MAP_CORRUPT || s == UT_ERR_MAP_EMPTY) << s;
        if (s == UT_OK) {
            const std::set<int64_t> ids = loaded_ids(m);
            for (int64_t id : ids) EXPECT_TRUE(expected.count(id)) << "arc " << id << " outside the box loaded";
            if (c.complete) {
                EXPECT_EQ(ids, expected);
            }
            ut_match match;
            (void)ut_map_match(m, kLat, kLon, std::nan(""), 50.0, &match);
            ut_map_close(m);
        }
    }
    // A file cut short at every 64 KiB: a status, never a crash.
    MapOptions o;
    o.rtree = true;
    const std::string path = dir_->file("full.gpkg");
    ASSERT_EQ(ut_test::write_test_map(path, arcs, o), "");
    std::ifstream in(path, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    for (size_t cut = 0; cut < bytes.size(); cut += 65536) {
        const std::string part = dir_->file("cut.gpkg");
        std::ofstream(part, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(cut));
        ut_map *m = nullptr;
        const ut_status s = ut_map_open_region(part.c_str(), b.min_lat, b.min_lon, b.max_lat, b.max_lon, &m);
        EXPECT_NE(s, UT_ERR_INTERNAL);
        ut_map_close(m);
    }
}

// The solver on a region map: the map-based modes say UT_ERR_MAP_OUTSIDE_REGION when the
// rough fix leaves the box (the standard mode still solves); after ut_map_recentre the same
// solver finds the street again, and solves as a solver on the whole map does.
TEST_F(MapRegion, SolverSaysOutsideRegionAndSolvesAfterARecentre) {
    ut_test::Scene sc;
    static ut_epoch e;
    ut_test::make_epoch(sc, ut_test::robust_sky(sc, 8, 3, 1, 2, true), &e);
    e.use_street_override = 0;
    std::memset(&e.street_override, 0, sizeof e.street_override);
    // A street of 400 m along the scene's azimuth through the rough fix (where the solver
    // matches), and a second one 5 km north.
    const double a = sc.street_azimuth_deg * ut_test::kPi / 180.0;
    auto street = [&](int64_t id, double north_m) {
        TestArc t;
        t.arc_id = id;
        t.w_left_m = sc.walls.w_left_m;
        t.w_right_m = sc.walls.w_right_m;
        t.h_left_m = sc.walls.h_left_m;
        t.h_right_m = sc.walls.h_right_m;
        for (double d : {-200.0, 200.0})
            t.points.push_back({e.rough_lon_deg + ut_test::east_deg(sc.lat_deg, d * std::sin(a)),
                                e.rough_lat_deg + ut_test::north_deg(sc.lat_deg, north_m + d * std::cos(a))});
        return t;
    };
    MapOptions o;
    o.rtree = true;
    const std::string path = dir_->file("scene.gpkg");
    ASSERT_EQ(ut_test::write_test_map(path, {street(1, 0.0), street(2, 5000.0)}, o), "");

    ut_map *whole = nullptr, *region = nullptr;
    ASSERT_EQ(ut_map_open(path.c_str(), &whole), UT_OK);
    const double far_lat = sc.lat_deg + ut_test::north_deg(sc.lat_deg, 5000.0);
    const Box far = box_around(far_lat, sc.lon_deg, 1000, 1000);
    ASSERT_EQ(ut_map_open_region(path.c_str(), far.min_lat, far.min_lon, far.max_lat, far.max_lon, &region), UT_OK);
    ut_solver *on_whole = nullptr, *on_region = nullptr;
    ASSERT_EQ(ut_solver_create(nullptr, whole, &on_whole), UT_OK);
    ASSERT_EQ(ut_solver_create(nullptr, region, &on_region), UT_OK);
    static ut_result rw, rr;
    ASSERT_EQ(ut_solve(on_whole, &e, &rw), UT_OK);
    EXPECT_NE(ut_solve(on_region, &e, &rr), UT_OK);
    EXPECT_EQ(rr.solutions[UT_MODE_STANDARD].status, UT_OK);
    for (int m : {UT_MODE_LOS_ONLY, UT_MODE_CORRECTED, UT_MODE_PROBABILISTIC})
        EXPECT_EQ(rr.solutions[m].status, UT_ERR_MAP_OUTSIDE_REGION) << "mode " << m;
    ASSERT_EQ(ut_map_recentre(region, e.rough_lat_deg, e.rough_lon_deg), UT_OK);
    // The same solver, the same handle: the street is found again.
    ASSERT_EQ(ut_solve(on_region, &e, &rr), UT_OK);
    EXPECT_EQ(rr.street.arc_id, 1);
    // Fresh solvers on either map give the same solutions bit for bit.
    ut_solver *fresh_whole = nullptr, *fresh_region = nullptr;
    ASSERT_EQ(ut_solver_create(nullptr, whole, &fresh_whole), UT_OK);
    ASSERT_EQ(ut_solver_create(nullptr, region, &fresh_region), UT_OK);
    ASSERT_EQ(ut_solve(fresh_whole, &e, &rw), UT_OK);
    ASSERT_EQ(ut_solve(fresh_region, &e, &rr), UT_OK);
    EXPECT_EQ(std::memcmp(&rr.street, &rw.street, sizeof rw.street), 0);
    for (int m = 0; m < UT_NUM_MODES; ++m)
        EXPECT_EQ(std::memcmp(rr.solutions[m].ecef_m, rw.solutions[m].ecef_m, sizeof rw.solutions[m].ecef_m), 0)
            << "mode " << m;
    ut_solver_destroy(fresh_whole);
    ut_solver_destroy(fresh_region);
    ut_solver_destroy(on_whole);
    ut_solver_destroy(on_region);
    ut_map_close(whole);
    ut_map_close(region);
}

}  // namespace
