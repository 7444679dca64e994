#include "trench/trench.hpp"

#include <cmath>
#include <limits>

namespace ut::trench {

EffectiveTrench effective(const ut_trench &trench, double antenna_height_m, double lateral_offset_m,
                          bool sat_on_right) {
    const double w_left_m = trench.w_left_m - lateral_offset_m;
    const double w_right_m = trench.w_right_m + lateral_offset_m;
    const double h_left_m = trench.h_left_m - antenna_height_m;
    const double h_right_m = trench.h_right_m - antenna_height_m;
    return {sat_on_right ? w_right_m : w_left_m, sat_on_right ? w_left_m : w_right_m,
            sat_on_right ? h_right_m : h_left_m, sat_on_right ? h_left_m : h_right_m};
}

Geometry classify_state(const ut_trench &trench, double antenna_height_m, double lateral_offset_m,
                        double sin_beta, double sin_el, double cos_el) {
    const bool sat_on_right = sin_beta > 0.0;
    const double a = std::fabs(sin_beta);
    const EffectiveTrench et = effective(trench, antenna_height_m, lateral_offset_m, sat_on_right);
    const double w_s = et.w_sat_side_m, w_o = et.w_opposite_m;
    const double h_s = et.h_sat_side_m, h_o = et.h_opposite_m;
    const int side_s = sat_on_right ? -1 : +1;
    const int side_o = -side_s;

    Geometry g{};
    g.el_los_rad = g.el_one_reflection_rad = std::numeric_limits<double>::quiet_NaN();

    // The unfolded ray rises by tan(el)/a per metre across the street, so a facade at
    // perpendicular distance d is cleared when d * sin_el >= h * a * cos_el.
    // Clearance tests in the multiplied form (no division by a or by cos(el)).
    const auto clears = [&](double distance_m, double height_m) {
        return distance_m * sin_el >= height_m * a * cos_el;
    };
    const auto reflects = [&](double distance_m, double height_m) {
        return distance_m * sin_el < height_m * a * cos_el;
    };

    // A satellite along the street axis, or a facade at or below the antenna on the
    // satellite side, is in view.
    if (a == 0.0 || clears(w_s, h_s)) {
        g.path = UT_PATH_LOS;
        g.extra_path_m = 0.0;
        g.reflecting_side = 0;
        return g;
    }
    const double projection = 2.0 * cos_el * a;
    // One reflection on the opposite facade, then over the satellite-side roof.
    if (reflects(w_o, h_o) && clears(2.0 * w_o + w_s, h_s)) {
        g.path = UT_PATH_ONE_REFLECTION;
        g.extra_path_m = projection * w_o;
        g.reflecting_side = side_o;
        return g;
    }
    // Two reflections: opposite facade, then the satellite-side facade (the last bounce).
    if (reflects(w_s, h_s) && reflects(2.0 * w_s + w_o, h_o) && clears(3.0 * w_s + 2.0 * w_o, h_s)) {
        g.path = UT_PATH_TWO_REFLECTIONS;
        g.extra_path_m = projection * (w_o + w_s);
        g.reflecting_side = side_s;
        return g;
    }
    g.path = UT_PATH_BLOCKED;
    g.extra_path_m = std::numeric_limits<double>::quiet_NaN();
    g.reflecting_side = 0;
    return g;
}

Geometry classify(const ut_trench &trench, double antenna_height_m, double lateral_offset_m, double sin_beta,
                  double sin_el, double cos_el) {
    Geometry g = classify_state(trench, antenna_height_m, lateral_offset_m, sin_beta, sin_el, cos_el);
    // Boundaries: el01 clears the satellite-side roof directly, el12 after one bounce.
    const double a = std::fabs(sin_beta);
    const EffectiveTrench et = effective(trench, antenna_height_m, lateral_offset_m, sin_beta > 0.0);
    const double rise = (et.h_sat_side_m > 0.0 ? et.h_sat_side_m : 0.0) * a;
    g.el_los_rad = std::atan2(rise, et.w_sat_side_m);
    g.el_one_reflection_rad = std::atan2(rise, et.w_sat_side_m + 2.0 * et.w_opposite_m);
    return g;
}

bool direct_through_opening(const ut_trench &trench, double antenna_height_m, double lateral_offset_m,
                            double along_track_m, const Opening *openings, size_t num_openings, double margin_m,
                            double sin_beta, double cos_beta, double sin_el, double cos_el) {
    const double a = std::fabs(sin_beta);
    if (a == 0.0) return false;  // along the axis: LOS already, no facade met
    const bool sat_on_right = sin_beta > 0.0;
    const EffectiveTrench et = effective(trench, antenna_height_m, lateral_offset_m, sat_on_right);
    const int side = sat_on_right ? -1 : +1;
    // Where the ray meets the satellite-side facade line, along the street.
    const double hit_m = along_track_m + et.w_sat_side_m * cos_beta / a;
    for (size_t k = 0; k < num_openings; ++k) {
        const Opening &o = openings[k];
        if (o.side != side) continue;
        if (along_track_m < o.start_m - margin_m || along_track_m > o.end_m + margin_m) continue;
        if (hit_m < o.start_m || hit_m > o.end_m) continue;
        if (cos_beta == 0.0 || et.h_sat_side_m <= 0.0) return true;
        // Inside the corridor the ray runs on until it reaches the opening's far end along the
        // street, horizontal distance |edge - along| / |cos beta|, rising tan(el) per metre.
        const double edge_m = cos_beta > 0.0 ? o.end_m : o.start_m;
        if (std::fabs(edge_m - along_track_m) * sin_el >= et.h_sat_side_m * std::fabs(cos_beta) * cos_el)
            return true;
    }
    return false;
}

}  // namespace ut::trench
