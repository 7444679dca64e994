// The urban trench geometry (docs: trench-model §1-2) as a pure function in radians.
// No I/O, no globals, no allocation. The C API in api_trench.cpp validates and converts.
#pragma once

#include <cstddef>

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

// Where the satellite-side facade is open onto a cross street (ut_opening; ut.h has the rule).
struct Opening {
    double start_m, end_m;  // along the street, start < end
    int side;               // +1 left, -1 right
};

// True when the direct ray is in view through an opening of the satellite-side facade (ut.h,
// ut_classify_with_openings): the antenna is within margin_m of the opening along the street,
// the ray meets that facade's line inside the opening, and it leaves the cross street's
// corridor (walls across the street at the opening's ends, as high as the facade) above them
// or runs down it. cos_beta = cos(sat azimuth - street azimuth). Inputs valid (caller-checked).
bool direct_through_opening(const ut_trench &trench, double antenna_height_m, double lateral_offset_m,
                            double along_track_m, const Opening *openings, size_t num_openings, double margin_m,
                            double sin_beta, double cos_beta, double sin_el, double cos_el);

}  // namespace ut::trench
