// C boundary of the trench geometry: validation, degrees -> radians, and back.
#include <cmath>

#include "core/abi.hpp"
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

extern "C" ut_status ut_classify_with_openings(const ut_trench *trench, double street_azimuth_deg,
                                               double antenna_height_m, double lateral_offset_m,
                                               double along_track_m, const ut_opening *openings,
                                               size_t num_openings, double sat_azimuth_deg,
                                               double sat_elevation_deg, ut_classification *out) {
    ut_classification c;
    const ut_status s = ut_classify(trench, street_azimuth_deg, antenna_height_m, lateral_offset_m,
                                    sat_azimuth_deg, sat_elevation_deg, &c);
    if (s != UT_OK) return s;
    if (openings == nullptr && num_openings > 0) return UT_ERR_NULL_ARGUMENT;
    if (!std::isfinite(along_track_m)) return UT_ERR_NOT_FINITE;
    if (num_openings > UT_MAX_OPENINGS_PER_ARC) return UT_ERR_OPENING_INVALID;
    ut::trench::Opening spans[UT_MAX_OPENINGS_PER_ARC];
    for (size_t k = 0; k < num_openings; ++k) {
        const ut_opening &o = openings[k];
        if (!std::isfinite(o.start_m) || !std::isfinite(o.end_m)) return UT_ERR_NOT_FINITE;
        if (!(o.end_m > o.start_m) || (o.side != 1 && o.side != -1)) return UT_ERR_OPENING_INVALID;
        if (o.reserved0 != 0 || !ut::abi::all_zero(o.reserved, sizeof o.reserved)) return UT_ERR_STRUCT_VERSION;
        spans[k] = {o.start_m, o.end_m, o.side};
    }
    double sin_beta = 0.0, cos_beta = 0.0, sin_el = 0.0, cos_el = 0.0;
    ut::sincos_deg(sat_azimuth_deg - street_azimuth_deg, &sin_beta, &cos_beta);
    ut::sincos_deg(sat_elevation_deg, &sin_el, &cos_el);
    if (c.path != UT_PATH_LOS &&
        ut::trench::direct_through_opening(*trench, antenna_height_m, lateral_offset_m, along_track_m, spans,
                                           num_openings, UT_OPENING_MARGIN_M, sin_beta, cos_beta, sin_el,
                                           cos_el)) {
        c.path = UT_PATH_LOS;
        c.extra_path_m = 0.0;
        c.reflecting_side = 0;
    }
    *out = c;
    return UT_OK;
}
