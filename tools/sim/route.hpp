// The vehicle: where it drives (a given line or a seeded drive on the road graph that
// favours streets lined with buildings on both sides), how fast (accelerate, cruise,
// stop at some intersections) and where in the lane (a slowly wandering offset).
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "scene.hpp"
#include "ut/gnss/truth.hpp"

namespace ut::sim {

struct RoadLine {
    std::int64_t id = 0;
    std::vector<Eigen::Vector2d> points;  // metric frame
};

struct VehicleState {
    double t_s = 0.0;                // since the start
    Eigen::Vector2d centre_m{0, 0};  // on the road centreline
    Eigen::Vector2d pos_m{0, 0};     // antenna footprint, centreline + lateral offset
    double heading_deg = 0.0;        // clockwise from grid north
    double speed_m_s = 0.0;
    double lateral_offset_m = 0.0;  // positive to the left of the driving direction
    std::int64_t arc_id = 0;        // the road line's source id
    // Antenna ellipsoidal height of a recorded trajectory; NaN: the flat ground + antenna.
    double ellipsoidal_height_m = std::numeric_limits<double>::quiet_NaN();
};

struct DriveOptions {
    double duration_s = 600.0;
    double rate_hz = 5.0;
    std::uint64_t seed = 1;
    double cruise_min_m_s = 8.0, cruise_max_m_s = 14.0;
    double accel_m_s2 = 1.5, decel_m_s2 = 2.0;
    double stop_probability = 0.35;  // at an intersection of 3+ streets
    double stop_min_s = 3.0, stop_max_s = 12.0;
    double lane_offset_m = -1.8;   // right-hand traffic: the lane centre is right of the axis
    double lateral_sigma_m = 0.4;  // slow wander around the lane centre
    double lateral_tau_s = 15.0;
};

// Seeded drive on the graph of the road lines (split where lines share a vertex).
// Throws std::runtime_error when the roads have no usable edge.
std::vector<VehicleState> auto_drive(const std::vector<RoadLine> &roads, const Scene &scene,
                                     const DriveOptions &opt, std::string *description);

// Drive along one line, turning back at its ends, stopping there.
std::vector<VehicleState> drive_line(const RoadLine &line, const DriveOptions &opt);

// First line feature of a GDAL vector file (GeoJSON, GPKG, ...), converted to the metric
// frame. Throws std::runtime_error with a message.
RoadLine read_route_line(const std::string &path, const std::string &layer,
                         const std::function<void(double, double, double *, double *)> &from_lonlat);

// A recorded trajectory (ut::gnss::read_truth) sampled every 1 / rate_hz from start for
// duration_s, in the metric frame, with its own heights; heading and speed from the
// motion over +-0.5 s. Throws std::runtime_error when the trajectory does not cover an
// epoch (a gap over 1.5 s or outside its time span).
std::vector<VehicleState> follow_trajectory(const ut::gnss::Truth &truth, const ut::gnss::GpsTime &start,
                                            const DriveOptions &opt,
                                            const std::function<void(double, double, double *, double *)> &from_lonlat);

// Fraction of sample points along a polyline with a facade within reach on both sides.
double both_sides_score(const Scene &scene, const std::vector<Eigen::Vector2d> &line, double reach_m = 40.0);

}  // namespace ut::sim
