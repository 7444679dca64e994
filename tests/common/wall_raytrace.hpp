// An independent brute-force ray trace between two vertical walls, written from first
// principles for the tests (it shares no code and no formula with sdk/trench).
//
// Street frame: x across the street, positive to the LEFT of the street direction;
// y along the street; z up. The left wall is the plane x = +w_left_m up to h_left_m,
// the right wall the plane x = -w_right_m up to h_right_m (heights above the road).
// The antenna is at (lateral_offset_m, 0, antenna_height_m).
//
// A path with k bounces is found by tracing back from the antenna: the ray leaves in
// the satellite's direction with its x component flipped k times, and is followed wall
// by wall: below a wall's top it reflects (x flips), at or above it passes over and
// escapes. The path is valid when it escapes after exactly k bounces. The extra length
// against the direct signal, for a plane wave, is the length of the bounced legs minus
// their projection on the satellite direction.
#pragma once

#include <cmath>

namespace ut_test {

struct Walls {
    double w_left_m, w_right_m, h_left_m, h_right_m;
};

struct TracedPath {
    bool valid;
    double extra_path_m;   // meaningful when valid
    int last_bounce_side;  // side of the bounce nearest the antenna (the signal's last): +1 left, -1 right, 0
                           // none
};

struct SatDirection {
    double x, y, z;  // unit vector toward the satellite in the street frame
};

// Satellite direction in the street frame, from plain trigonometry in radians.
inline SatDirection street_frame_direction(double street_azimuth_rad, double sat_azimuth_rad,
                                           double sat_elevation_rad) {
    const double east = std::cos(sat_elevation_rad) * std::sin(sat_azimuth_rad);
    const double north = std::cos(sat_elevation_rad) * std::cos(sat_azimuth_rad);
    // Street axis (east, north) = (sin a, cos a); its left normal = (-cos a, sin a).
    const double along = east * std::sin(street_azimuth_rad) + north * std::cos(street_azimuth_rad);
    const double left = -east * std::cos(street_azimuth_rad) + north * std::sin(street_azimuth_rad);
    return {left, along, std::sin(sat_elevation_rad)};
}

inline TracedPath trace_with_bounces(const Walls &walls, double antenna_height_m, double lateral_offset_m,
                                     const SatDirection &u, int bounces_wanted) {
    double px = lateral_offset_m, pz = antenna_height_m;
    double rx = (bounces_wanted % 2 == 0) ? u.x : -u.x;
    const double ry = u.y, rz = u.z;  // unchanged by vertical mirrors parallel to the street
    // Extra length = sum over legs of s * (1 - u.r): each leg's length less its
    // projection on the satellite direction, summed in the well-conditioned form
    // 1 - u.r = |u - r|^2 / 2 (unit vectors), so near-grazing legs keep their precision.
    double extra_m = 0.0;
    int bounces = 0;
    int last_side = 0;
    for (;;) {
        if (rx == 0.0) break;  // runs parallel to the walls: escapes
        const bool to_left = rx > 0.0;
        const double wall_x = to_left ? walls.w_left_m : -walls.w_right_m;
        const double wall_h = to_left ? walls.h_left_m : walls.h_right_m;
        const double s = (wall_x - px) / rx;
        const double qz = pz + s * rz;
        if (qz >= wall_h) break;  // passes over the wall top
        extra_m += s * 0.5 * ((u.x - rx) * (u.x - rx) + (u.y - ry) * (u.y - ry) + (u.z - rz) * (u.z - rz));
        px = wall_x;
        pz = qz;
        rx = -rx;
        // Traced backwards, the first bounce met is the last one the signal makes.
        if (bounces == 0) last_side = to_left ? +1 : -1;
        if (++bounces > bounces_wanted) return {false, 0.0, 0};
    }
    if (bounces != bounces_wanted) return {false, 0.0, 0};
    return {true, extra_m, last_side};
}

// The deterministic choice: LOS if it exists, else one reflection, else two, else blocked (3).
struct TracedState {
    int state;  // 0 LOS, 1, 2, 3 blocked
    double extra_path_m;
    int last_bounce_side;
};

inline TracedState trace_state(const Walls &walls, double street_azimuth_rad, double antenna_height_m,
                               double lateral_offset_m, double sat_azimuth_rad, double sat_elevation_rad) {
    const SatDirection u = street_frame_direction(street_azimuth_rad, sat_azimuth_rad, sat_elevation_rad);
    for (int k = 0; k <= 2; ++k) {
        const TracedPath p = trace_with_bounces(walls, antenna_height_m, lateral_offset_m, u, k);
        if (p.valid) return {k, p.extra_path_m, p.last_bounce_side};
    }
    return {3, NAN, 0};
}

}  // namespace ut_test
