// An independent nearest-segment search for the map tests: every segment of every arc,
// in the East-North-Up tangent plane at the query point (through ECEF), no index.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Dense>

#include "core/geodesy.hpp"
#include "map/map_test_util.hpp"

namespace ut_test {

struct BruteArcResult {
    double distance_m = HUGE_VAL;  // closest point
    double score = HUGE_VAL;       // best over segments of distance + 20 |sin(heading - segment azimuth)|
    double scored_distance_m = 0;  // distance of the best-scoring point
    double along_m = 0;            // along-track of the best-scoring point
    double lateral_m = 0;
    double azimuth_deg = 0;
    bool at_vertex = false;  // the best point is a segment end: its side and azimuth depend on the segment
    bool on_edge = false;    // a segment lies within a millimetre of the reach: in or out are both right
};

class BruteForce {
  public:
    explicit BruteForce(const std::vector<TestArc> &arcs) {
        for (const TestArc &a : arcs) {
            std::vector<Eigen::Vector3d> e;
            for (const auto &p : a.points)
                e.push_back(ut::geodetic_to_ecef(
                    {p.lat_deg * ut_test::kPi / 180, p.lon_deg * ut_test::kPi / 180, 0}));
            ecef_.push_back(e);
        }
    }

    // One result per arc, in the tangent plane at the query; scores only from points within reach.
    std::vector<BruteArcResult> evaluate(double lat_deg, double lon_deg, double heading_deg,
                                         double reach_m) const {
        const double lat = lat_deg * ut_test::kPi / 180, lon = lon_deg * ut_test::kPi / 180;
        const Eigen::Vector3d q = ut::geodetic_to_ecef({lat, lon, 0});
        const Eigen::Matrix3d r = ut::ecef_to_enu_rotation(lat, lon);
        std::vector<BruteArcResult> out(ecef_.size());
        for (size_t i = 0; i < ecef_.size(); ++i) {
            double along_m = 0;
            for (size_t k = 0; k + 1 < ecef_[i].size(); ++k) {
                const Eigen::Vector3d a3 = r * (ecef_[i][k] - q), b3 = r * (ecef_[i][k + 1] - q);
                const Eigen::Vector2d a(a3.x(), a3.y()), b(b3.x(), b3.y());
                const Eigen::Vector2d ab = b - a;
                const double len = ab.norm();
                if (len == 0) continue;
                const double t = std::clamp(-a.dot(ab) / ab.squaredNorm(), 0.0, 1.0);
                const Eigen::Vector2d p = a + t * ab;
                const double dist = p.norm();
                const double az_deg = std::atan2(ab.x(), ab.y()) * 180 / ut_test::kPi;
                double penalty = 0;
                if (!std::isnan(heading_deg))
                    penalty = 20.0 * std::fabs(std::sin((heading_deg - az_deg) * ut_test::kPi / 180));
                BruteArcResult &res = out[i];
                res.distance_m = std::min(res.distance_m, dist);
                res.on_edge = res.on_edge || std::fabs(dist - reach_m) < 1e-3;
                if (dist <= reach_m && dist + penalty < res.score) {
                    res.score = dist + penalty;
                    res.scored_distance_m = dist;
                    res.along_m = along_m + t * len;
                    const double cross = ab.x() * (-a.y()) - ab.y() * (-a.x());  // ab x (q - a)
                    res.lateral_m = cross > 0 ? dist : -dist;
                    res.azimuth_deg = az_deg < 0 ? az_deg + 360 : az_deg;
                    res.at_vertex = t == 0.0 || t == 1.0;
                }
                along_m += len;
            }
        }
        return out;
    }

  private:
    std::vector<std::vector<Eigen::Vector3d>> ecef_;
};

}  // namespace ut_test
