// C boundary of the trench geometry: validation, degrees -> radians, and back.
#include <cmath>

#include "core/angles.hpp"
#include "trench/trench.hpp"
#include "urbantrench/ut.h"

extern "C" ut_status ut_classify(const ut_trench *trench, double street_azimuth_deg, double antenna_height_m,
                                 double lateral_offset_m, double sat_azimuth_deg, double sat_elevation_deg,
                                 ut_classification *out) {
    if (trench == nullptr || out == nullptr) return UT_ERR_NULL_ARGUMENT;
    const double values[] = {trench->w_left_m,  trench->w_right_m,  trench->h_left_m,
                             trench->h_right_m, street_azimuth_deg, antenna_height_m,
                             lateral_offset_m,  sat_azimuth_deg,    sat_elevation_deg};
    for (double v : values) {
        if (!std::isfinite(v)) return UT_ERR_NOT_FINITE;
    }
    if (trench->w_left_m <= 0.0 || trench->w_right_m <= 0.0) return UT_ERR_WIDTH_NOT_POSITIVE;
    if (trench->h_left_m < 0.0 || trench->h_right_m < 0.0) return UT_ERR_HEIGHT_NEGATIVE;
    if (sat_elevation_deg < 0.0 || sat_elevation_deg > 90.0) return UT_ERR_ELEVATION_OUT_OF_RANGE;
    if (!(lateral_offset_m > -trench->w_right_m && lateral_offset_m < trench->w_left_m)) {
        return UT_ERR_ANTENNA_OUTSIDE_TRENCH;
    }

    double sin_beta = 0.0, cos_beta = 0.0, sin_el = 0.0, cos_el = 0.0;
    ut::sincos_deg(sat_azimuth_deg - street_azimuth_deg, &sin_beta, &cos_beta);
    ut::sincos_deg(sat_elevation_deg, &sin_el, &cos_el);
    const ut::trench::Geometry g =
        ut::trench::classify(*trench, antenna_height_m, lateral_offset_m, sin_beta, sin_el, cos_el);
    out->path = g.path;
    out->extra_path_m = g.extra_path_m;
    out->el_los_deg = ut::to_degrees(ut::Radians{g.el_los_rad}).value;
    out->el_one_reflection_deg = ut::to_degrees(ut::Radians{g.el_one_reflection_rad}).value;
    out->reflecting_side = g.reflecting_side;
    return UT_OK;
}
