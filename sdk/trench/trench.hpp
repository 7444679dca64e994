// The urban trench geometry (docs: trench-model §1-2) as a pure function in radians.
// No I/O, no globals, no allocation. The C API in api_trench.cpp validates and converts.
#pragma once

#include "urbantrench/ut.h"

namespace ut::trench {

// The trench as the antenna sees it: widths from the antenna, heights above it.
struct EffectiveTrench {
    double w_sat_side_m;  // W_s' > 0
    double w_opposite_m;  // W_o' > 0
    double h_sat_side_m;  // H_s' (may be <= 0: masks nothing)
    double h_opposite_m;  // H_o'
};

// The widths and heights seen from an antenna lateral_offset_m left of the axis, for a
// satellite on the right (sat_on_right) or the left of the street.
EffectiveTrench effective(const ut_trench &trench, double antenna_height_m, double lateral_offset_m,
                          bool sat_on_right);

struct Geometry {
    ut_path path;
    double extra_path_m;           // 0 LOS, > 0 reflections, NaN blocked
    double el_los_rad;             // el01
    double el_one_reflection_rad;  // el12
    int reflecting_side;           // +1 left, -1 right, 0 none
};

// sin_beta = sin(sat azimuth - street azimuth), > 0: satellite on the right.
// Inputs must be valid (checked by the caller): widths > 0, elevation in [0, pi/2].
Geometry classify(const ut_trench &trench, double antenna_height_m, double lateral_offset_m, double sin_beta,
                  double sin_el, double cos_el);

// The same state, extra path and side without the two boundary elevations (NaN there):
// no transcendental function, for the solver's inner loop.
Geometry classify_state(const ut_trench &trench, double antenna_height_m, double lateral_offset_m,
                        double sin_beta, double sin_el, double cos_el);

}  // namespace ut::trench
