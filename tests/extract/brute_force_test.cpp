// The R-tree casting against a brute-force cast on real footprints: every station ray is
// intersected with every building's boundary by GEOS (through OGR), with no index and
// none of the extractor's intersection code, and the per-side medians must agree.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <memory>

#include <ogr_geometry.h>

#include "urbantrench/extract/extract.hpp"
#include "scene.hpp"
#include "common/data_dir.hpp"

namespace ux = ut::extract;

namespace {

using ut_test::data_dir;

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct BruteBuilding {
    std::unique_ptr<OGRPolygon> poly;
    OGREnvelope env;
    double height_m;
};

// Station k of n on an arc of length L sits at (k + 1/2) L / n, n = max(1, round(L / spacing)):
// the documented station rule, restated here.
void point_and_normal(const std::vector<ux::XY> &pts, double s, double &x, double &y, double &nx,
                      double &ny) {
    double acc = 0;
    for (size_t i = 1; i < pts.size(); ++i) {
        const double dx = pts[i].x_m - pts[i - 1].x_m, dy = pts[i].y_m - pts[i - 1].y_m,
                     len = std::hypot(dx, dy);
        if (acc + len >= s || i + 1 == pts.size()) {
            const double u = std::min(1.0, std::max(0.0, (s - acc) / len));
            x = pts[i - 1].x_m + u * dx;
            y = pts[i - 1].y_m + u * dy;
            nx = -dy / len;  // left normal
            ny = dx / len;
            return;
        }
        acc += len;
    }
}

// Nearest boundary crossing along the ray, by GEOS; -1 if none within max_m.
double brute_cast(const std::vector<BruteBuilding> &bs, double x, double y, double dx, double dy,
                  double max_m, double &height_m) {
    OGRLineString ray;
    ray.addPoint(x, y);
    ray.addPoint(x + dx * max_m, y + dy * max_m);
    OGREnvelope re;
    ray.getEnvelope(&re);
    OGRPoint origin(x, y);
    std::vector<std::pair<double, double>> hits;  // distance, height
    for (const BruteBuilding &b : bs) {
        if (!b.env.Intersects(re)) continue;
        std::unique_ptr<OGRGeometry> boundary(b.poly->Boundary());
        std::unique_ptr<OGRGeometry> hit(ray.Intersection(boundary.get()));
        if (!hit || hit->IsEmpty()) continue;
        const double d = origin.Distance(hit.get());
        if (d > 1e-6) hits.emplace_back(d, b.height_m);
    }
    if (hits.empty()) return -1;
    double best = hits[0].first;
    for (const auto &h : hits) best = std::min(best, h.first);
    // Walls within 5 cm along the ray are one wall, as tall as the tallest of them.
    height_m = 0;
    for (const auto &h : hits)
        if (h.first <= best + 0.05) height_m = std::max(height_m, h.second);
    return best;
}

}  // namespace

TEST(ExtractBruteForce, HelsinkiSidesMatchAnUnindexedGeosCast) {
    const std::string pbf = data_dir() + "/osm/helsinki-center-2019.osm.pbf";
    if (!ut_test::exists(pbf)) GTEST_SKIP() << "real data absent: " << pbf << " (set UT_DATA_DIR)";
    ux::LayerOptions lo;
    lo.osm_path = pbf;
    const ux::LayerData data = ux::read_layers(lo);
    const auto arcs = ux::split_roads(data.roads);
    const ux::CastOptions co;
    const auto profiles = ux::cast_arcs(arcs, data.buildings, co);
    ASSERT_EQ(profiles.size(), arcs.size());

    std::vector<BruteBuilding> bs;
    for (const ux::Building &b : data.buildings) {
        BruteBuilding bb;
        bb.poly = std::make_unique<OGRPolygon>();
        auto add_ring = [&](const ux::Ring &r) {
            auto *ring = new OGRLinearRing();
            for (const ux::XY &p : r) ring->addPoint(p.x_m, p.y_m);
            ring->closeRings();
            bb.poly->addRingDirectly(ring);
        };
        add_ring(b.outer);
        for (const auto &h : b.holes) add_ring(h);
        bb.poly->getEnvelope(&bb.env);
        bb.height_m = b.height_m;
        bs.push_back(std::move(bb));
    }

    size_t compared = 0;
    for (size_t i = 0; i < profiles.size(); i += 7) {  // every 7th arc keeps the test quick
        const ux::ArcProfile &p = profiles[i];
        const double len = p.arc.length_m;
        const int n = std::max(1, static_cast<int>(std::lround(len / co.station_spacing_m)));
        std::vector<double> wl, hl, wr, hr;
        int cast = 0;
        for (int k = 0; k < n; ++k) {
            double x = 0, y = 0, nx = 0, ny = 0;
            point_and_normal(p.arc.points, (k + 0.5) * len / n, x, y, nx, ny);
            OGRPoint pt(x, y);
            OGREnvelope pe;
            pt.getEnvelope(&pe);
            bool inside = false;
            for (const BruteBuilding &b : bs)
                if (b.env.Contains(pe) && b.poly->Contains(&pt)) inside = true;
            if (inside) continue;
            ++cast;
            double h = 0;
            double d = brute_cast(bs, x, y, nx, ny, co.max_distance_m, h);
            if (d > 0) {
                wl.push_back(d);
                hl.push_back(h);
            }
            d = brute_cast(bs, x, y, -nx, -ny, co.max_distance_m, h);
            if (d > 0) {
                wr.push_back(d);
                hr.push_back(h);
            }
        }
        ASSERT_EQ(p.stations, n) << "arc " << p.arc.arc_id;
        ASSERT_EQ(p.stations - p.stations_inside, cast) << "arc " << p.arc.arc_id;
        ASSERT_EQ(p.left.hits, static_cast<int>(wl.size())) << "arc " << p.arc.arc_id;
        ASSERT_EQ(p.right.hits, static_cast<int>(wr.size())) << "arc " << p.arc.arc_id;
        if (!wl.empty()) {
            EXPECT_NEAR(p.left.width_m, median(wl), 1e-6) << "arc " << p.arc.arc_id;
            EXPECT_NEAR(p.left.height_m, median(hl), 1e-9) << "arc " << p.arc.arc_id;
        }
        if (!wr.empty()) {
            EXPECT_NEAR(p.right.width_m, median(wr), 1e-6) << "arc " << p.arc.arc_id;
            EXPECT_NEAR(p.right.height_m, median(hr), 1e-9) << "arc " << p.arc.arc_id;
        }
        ++compared;
    }
    EXPECT_GT(compared, 100u);
}
