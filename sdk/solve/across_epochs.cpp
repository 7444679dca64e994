// What one epoch hands the next (sdk/evidence): the probabilities and C/N0 carried to the
// next epoch, the Doppler velocity, and the motion state ut_solver_predict() reads.
#include "solve/solver_state.hpp"

namespace ut::solver {

// What each satellite carries from the last epoch, in the street chosen for this one.
void prepare_evidence(ut_solver &s, const ut_epoch &e) {
    for (int i = 0; i < s.num_sats; ++i) {
        SatInput &si = s.sats[i];
        si.has_carried =
            s.has_street && si.usable &&
            ut::evidence::carried(s.persistence, s.memory, static_cast<int>(e.sats[i].constellation),
                                  e.sats[i].prn, s.epoch_time_s, s.street.azimuth_rad, si.carried,
                                  &si.carried_share);
    }
}

// This solve's outcome for the memory: each satellite's probabilities without the C/N0
// (prior, persistence and residuals: what persistence carries), and whether geometry and
// residuals alone make it LOS (what the C/N0 reference learns from).
void build_offer(ut_solver &s, const ut_epoch &e, const ut_result &res) {
    const ut_solver_config &c = s.cfg;
    ut::evidence::EpochOffer &o = s.offer;
    const ut_solution &prob = res.solutions[UT_MODE_PROBABILISTIC];
    const bool solved =
        (c.modes & UT_MODE_BIT(UT_MODE_PROBABILISTIC)) && prob.status == UT_OK && s.has_street;
    o.time_s = s.epoch_time_s;
    o.score = solved && finite(prob.log_likelihood) ? prob.log_likelihood
                                                    : -std::numeric_limits<double>::infinity();
    o.street_az_rad = s.has_street ? s.street.azimuth_rad : kNaN;
    o.num_sats = s.num_sats;
    for (int i = 0; i < s.num_sats; ++i) {
        const SatInput &si = s.sats[i];
        ut::evidence::SatOffer &so = o.sats[i];
        so.constellation = static_cast<int>(e.sats[i].constellation);
        so.prn = e.sats[i].prn;
        so.el_rad = si.el_rad;
        so.cn0_dbhz = si.cn0_dbhz;
        so.los_judged = so.has_prob = false;
        so.has_carrier = si.has_carrier;
        so.carrier = si.carrier;
        if (!solved || !si.usable) continue;
        const SatTrench &t = s.trench[i];
        for (int st = 0; st < kNumStates; ++st) so.prob[st] = t.blended[st];
        apply_likelihood(t.residual_ll, so.prob);
        so.has_prob = true;
        so.los_judged = c.cn0_reference_learned && t.geo_p0 >= 0.5 &&
                        so.prob[kStateLos] >= c.cn0_ref_los_threshold && finite(si.cn0_dbhz);
    }
    o.motion.valid = false;
}

// The receiver velocity and clock drift from the pseudorange rates at the report position r
// (ut.h "Motion and carrier smoothing"): weighted least squares, rates of probably reflected
// signals weighted down, then at most three robust exclusions. Writes the result's velocity
// and the offer's motion.
void estimate_velocity(ut_solver &s, const Vec3 &r, ut_result *res) {
    using Mat4 = Eigen::Matrix4d;
    using Vec4 = Eigen::Vector4d;
    for (double &v : res->velocity_enu_mps) v = kNaN;
    res->velocity_sigma_h_mps = kNaN;
    const ut::evidence::EpochOffer &o = s.offer;
    Eigen::Matrix<double, 1, 4> rows[kMaxSatellites];
    double y[kMaxSatellites], w[kMaxSatellites];
    bool in[kMaxSatellites];
    int n = 0;
    for (int i = 0; i < s.num_sats; ++i) {
        const SatInput &si = s.sats[i];
        if (!si.usable || !si.has_rate) continue;
        const Vec3 sat = sagnac_rotated(si.sat_ecef, r);
        const Vec3 u = (sat - r).normalized();
        rows[n] << -u.x(), -u.y(), -u.z(), 1.0;
        y[n] = si.rate_mps - u.dot(si.sat_velocity);
        double sigma = si.rate_sigma_mps;
        if (o.sats[i].has_prob) sigma /= std::fmax(o.sats[i].prob[kStateLos], 0.05);
        w[n] = 1.0 / (sigma * sigma);
        in[n] = true;
        ++n;
    }
    int used = n;
    Vec4 sol = Vec4::Zero();
    Mat4 cov = Mat4::Zero();
    double factor = 1.0;
    for (int pass = 0; pass <= 3; ++pass) {
        if (used < 5) return;
        Mat4 normal = Mat4::Zero();
        Vec4 rhs = Vec4::Zero();
        for (int k = 0; k < n; ++k) {
            if (!in[k]) continue;
            normal.noalias() += w[k] * rows[k].transpose() * rows[k];
            rhs.noalias() += w[k] * y[k] * rows[k].transpose();
        }
        const Eigen::LDLT<Mat4> ldlt(normal);
        if (ldlt.info() != Eigen::Success || !(ldlt.rcond() > 1e-12)) return;
        sol = ldlt.solve(rhs);
        cov = ldlt.solve(Mat4::Identity());
        // w-tests (residual over its own sigma with the row's redundancy); the scale is what
        // the rows other than the worst say of the noise, so that a noisier receiver than
        // range_rate_sigma_mps widens the threshold itself while one fault does not.
        double chi2 = 0.0, worst_w2 = -1.0;
        int worst = -1, m = 0;
        for (int k = 0; k < n; ++k) {
            if (!in[k]) continue;
            ++m;
            const double res_k = y[k] - rows[k].dot(sol);
            chi2 += w[k] * res_k * res_k;
            const double h = w[k] * rows[k].dot(cov * rows[k].transpose());
            const double w2 = h < 1.0 - 1e-9 ? w[k] * res_k * res_k / (1.0 - h) : 0.0;
            if (w2 > worst_w2) worst_w2 = w2, worst = k;
        }
        factor = std::fmax(1.0, chi2 / (m - 4));
        if (pass == 3 || m < 6 || worst < 0) break;
        const double scale2 = std::fmax(1.0, (chi2 - worst_w2) / (m - 5));
        if (worst_w2 <= 16.0 * scale2) break;
        in[worst] = false;
        --used;
    }
    if (!sol.allFinite() || !cov.allFinite()) return;
    const LocalFrame frame = local_frame(r);
    const Vec3 v_ecef = sol.head<3>();
    const Eigen::Matrix3d v_cov = factor * cov.topLeftCorner<3, 3>();
    const Vec3 v_enu = frame.enu * v_ecef;
    const Eigen::Matrix3d v_cov_enu = frame.enu * v_cov * frame.enu.transpose();
    for (int k = 0; k < 3; ++k) res->velocity_enu_mps[k] = v_enu(k);
    res->velocity_sigma_h_mps = std::sqrt(std::fmax(v_cov_enu(0, 0) + v_cov_enu(1, 1), 0.0));
    ut::evidence::MotionState &ms = s.offer.motion;
    ms.has_velocity = true;
    for (int a = 0; a < 3; ++a) {
        ms.v[a] = v_ecef(a);
        for (int b = 0; b < 3; ++b) ms.vcov[a][b] = v_cov(a, b);
    }
}

// The report solution as the offer's motion state (velocity filled by estimate_velocity).
void offer_motion(ut_solver &s, const ut_epoch &e, const ut_result &res) {
    ut::evidence::MotionState &ms = s.offer.motion;
    ms.valid = false;
    ms.has_velocity = false;
    const ut_solution &sol = res.solutions[res.report_mode];
    if (!(s.cfg.modes & UT_MODE_BIT(res.report_mode)) || sol.status != UT_OK) return;
    ms.valid = true;
    ms.mode = static_cast<int>(res.report_mode);
    ms.time_s = s.epoch_time_s;
    ms.gps_week = e.gps_week;
    ms.tow_s = e.tow_s;
    for (int a = 0; a < 3; ++a) {
        ms.x[a] = sol.ecef_m[a];
        for (int b = 0; b < 3; ++b) ms.cov[a][b] = sol.cov_ecef_m2[a][b];
    }
}

}  // namespace ut::solver
