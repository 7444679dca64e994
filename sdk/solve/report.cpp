// The per-satellite street report (ut_sat_result) at the report position, in the local
// frame there.
#include "solve/solver_state.hpp"

namespace ut::solver {

// The local frame at r (solver_state.hpp).
LocalFrame local_frame(const Vec3 &r) {
    LocalFrame f;
    f.origin = ut::ecef_to_geodetic(r);
    f.origin_ecef = r;
    f.enu = ut::ecef_to_enu_rotation(f.origin.lat_rad, f.origin.lon_rad);
    const double sl = std::sin(f.origin.lat_rad);
    const double w = std::sqrt(1.0 - ut::kWgs84E2 * sl * sl);
    f.normal_radius_m = ut::kWgs84A_m / w;
    f.meridian_radius_m = ut::kWgs84A_m * (1.0 - ut::kWgs84E2) / (w * w * w);
    return f;
}

ut::Geodetic nearby_geodetic(const LocalFrame &f, const Vec3 &p) {
    const Vec3 d = f.enu * (p - f.origin_ecef);
    const double h = f.origin.height_m;
    return {f.origin.lat_rad + d.y() / (f.meridian_radius_m + h),
            f.origin.lon_rad + d.x() / ((f.normal_radius_m + h) * std::cos(f.origin.lat_rad)),
            h + d.z() + (d.x() * d.x() + d.y() * d.y()) / (2.0 * f.normal_radius_m)};
}

static ut_facade facade_of(const ut_solver &s, const SatGeometry &g, const Vec3 &r, const LocalFrame &frame,
                           ut_path path) {
    ut_facade f;
    f.valid = 0;
    f.lat_deg = f.lon_deg = f.height_m = f.azimuth_deg = kNaN;
    if (path != UT_PATH_ONE_REFLECTION && path != UT_PATH_TWO_REFLECTIONS) return f;
    const Street &st = s.street;
    // Traced back from the antenna, the last leg arrives along the apparent direction:
    // the mirrored one for one bounce (opposite facade), the direct one for two (same side).
    const bool last_on_left = (path == UT_PATH_ONE_REFLECTION) == g.on_right;
    const Vec3 dir = path == UT_PATH_ONE_REFLECTION ? g.u_one : g.u_two;
    const double plane = last_on_left ? st.c_left : st.c_right;
    const double along_normal = st.left_normal.dot(dir);
    if (along_normal == 0.0) return f;
    const double t = (plane - st.left_normal.dot(r)) / along_normal;
    const ut::Geodetic p = nearby_geodetic(frame, r + t * dir);
    f.valid = 1;
    f.lat_deg = p.lat_rad * ut::kDegPerRad;
    f.lon_deg = p.lon_rad * ut::kDegPerRad;
    f.height_m = p.height_m;
    // The left facade faces the street's right (azimuth + 90), the right one its left.
    f.azimuth_deg = ut::wrap_360_deg(st.azimuth_rad * ut::kDegPerRad + (last_on_left ? 90.0 : 270.0));
    return f;
}

// reuse_probabilistic: the probabilistic mode converged at r, so its last per-satellite
// geometry and trench state are those of r (to within the convergence step).
void report_satellites(ut_solver &s, const ut_epoch &e, const Vec3 &r, bool reuse_probabilistic,
                       ut_result *res) {
    const LocalFrame frame = local_frame(r);
    const double offset = s.has_street ? lateral_offset(s.street, r) : 0.0;
    for (int i = 0; i < s.num_sats; ++i) {
        ut_sat_result &sr = res->sats[i];
        const SatInput &si = s.sats[i];
        sr.constellation = e.sats[i].constellation;
        sr.prn = e.sats[i].prn;
        const Vec3 u_enu = frame.enu * (si.sat_ecef - r).normalized();
        sr.azimuth_deg = ut::wrap_360_deg(std::atan2(u_enu.x(), u_enu.y()) * ut::kDegPerRad);
        sr.elevation_deg = std::asin(u_enu.z() > 1.0 ? 1.0 : u_enu.z()) * ut::kDegPerRad;
        sr.sigma_m = std::sqrt(si.noise_var);
        sr.cn0_los_reference_dbhz = si.usable ? si.cn0_los_mean_dbhz : kNaN;
        sr.classification.path = UT_PATH_LOS;
        sr.classification.extra_path_m = kNaN;
        sr.classification.el_los_deg = sr.classification.el_one_reflection_deg = kNaN;
        sr.classification.reflecting_side = 0;
        sr.prob_los = sr.prob_one_reflection = sr.prob_two_reflections = sr.prob_blocked = kNaN;
        sr.expected_extra_path_m = sr.extra_path_sigma_m = kNaN;
        sr.reflecting_facade = facade_of(s, s.geo[i], r, frame, UT_PATH_LOS);
        if (!s.has_street) continue;
        SatGeometry g;
        SatTrench t;
        // A satellite the probabilistic FDE excluded kept the geometry of an earlier solve.
        if (reuse_probabilistic && si.usable && !s.out[UT_MODE_PROBABILISTIC].fde_excluded[i]) {
            g = s.geo[i];
            t = s.trench[i];
        } else {
            evaluate_geometry(s, i, r, &s.street, offset, &g);
            trench_probabilities(s, g, offset, si, &t);
        }
        t.det = classify_full(s, g, offset);  // the deterministic state with el01 and el12
        sr.classification.path = t.det.path;
        sr.classification.extra_path_m = t.det.extra_path_m;
        sr.classification.el_los_deg = t.det.el_los_rad * ut::kDegPerRad;
        sr.classification.el_one_reflection_deg = t.det.el_one_reflection_rad * ut::kDegPerRad;
        sr.classification.reflecting_side = t.det.reflecting_side;
        sr.prob_los = t.prob[kStateLos];
        sr.prob_one_reflection = t.prob[kStateOne];
        sr.prob_two_reflections = t.prob[kStateTwo];
        sr.prob_blocked = t.prob[kStateBlocked];
        double means[kNumStates];
        state_means(s, g, means);
        double m1 = 0.0, m2 = 0.0;
        for (int st = 0; st < kNumStates; ++st)
            m1 += t.prob[st] * means[st], m2 += t.prob[st] * (t.var[st] + sqr(means[st]));
        sr.expected_extra_path_m = m1;
        sr.extra_path_sigma_m = std::sqrt(std::fmax(m2 - m1 * m1, 0.0));
        sr.reflecting_facade = facade_of(s, g, r, frame, t.det.path);
    }
}

}  // namespace ut::solver
