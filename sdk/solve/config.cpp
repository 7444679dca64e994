// The solver configuration: its defaults (ut_solver_config_default) and the checks
// ut_solver_create() makes of it.
#include "solve/solver_state.hpp"

namespace ut::solver {

ut_solver_config default_config() {
    ut_solver_config c;
    std::memset(&c, 0, sizeof c);
    c.struct_size = sizeof c;
    c.modes = UT_MODES_ALL;
    c.elevation_mask_deg = 5.0;
    c.sigma0_m = 2.0;
    c.min_weight_elevation_deg = 5.0;
    c.cn0_ref_dbhz = 45.0;
    c.cn0_max_penalty_db = 20.0;
    c.iono_sigma_m = 5.0;
    c.klobuchar_valid = 0;
    c.max_iterations = 20;
    c.convergence_m = 1e-4;
    c.reclassify_iterations = 3;
    c.antenna_height_m = 1.5;
    c.match_radius_m = 30.0;
    c.prob_form = UT_PROB_RAMP;
    c.ramp_width_los_deg = 4.0;
    c.ramp_width_reflection_deg = 4.0;
    c.cdf_min_sigma_deg = 0.5;
    c.lateral_sigma_m = 1.0;
    c.blocked_extra_path_mean_m = 34.7;  // docs/calibration.md: the real Berlin drive
    c.blocked_extra_path_sigma_m = 40.0;
    c.prob_deweight = 1;
    c.mixture = UT_MIXTURE_CLOSED_FORM;
    c.prune_weight = 1e-9;
    c.max_hypotheses = 200000;
    c.k_hpl = 6.18;
    c.k_vpl = 5.33;
    c.k_utpl = 6.18;
    c.street_azimuth_sigma_deg = 5.0;
    c.prior_floor = 0.15;
    c.cn0_evidence = 1;
    c.cn0_los_zenith_dbhz = 47.0;
    c.cn0_los_rolloff_db = 13.0;
    c.cn0_sigma_db = 3.0;
    c.cn0_reflection_loss_db = 9.0;
    c.residual_evidence = 1;
    c.residual_sigma_scale = 2.0;
    c.utpl_variance_factor = 1;
    c.cn0_reference_learned = 1;
    c.cn0_ref_prior_weight = 50.0;
    c.cn0_ref_quantile = 0.5;
    c.cn0_ref_time_constant_s = 120.0;
    c.cn0_ref_los_threshold = 0.8;
    c.cn0_prior_max_log_ratio = 1.0;
    c.persistence_weight = 0.5;
    c.persistence_time_constant_s = 2.0;
    c.persistence_max_gap_s = 1.5;
    c.persistence_max_turn_deg = 20.0;
    c.state_decision = UT_DECISION_EVIDENCE;
    c.integrity_monitoring = 1;
    c.max_exclusions = 4;
    c.false_alarm_prob = 1e-3;
    c.integrity_risk_h_prob = 1e-3;
    c.integrity_risk_v_prob = 1e-3;
    c.sat_fault_prob = 1e-3;
    c.nlos_fault_prob = 0.01;
    c.max_unmonitored_prob = 1e-4;
    c.velocity_estimation = 1;
    c.carrier_smoothing = 1;
    c.carrier_smoothing_window_s = 20.0;
    c.carrier_slip_threshold_m = 10.0;
    c.range_rate_sigma_mps = 0.2;
    c.prediction_accel_sigma_mps2 = 2.0;
    c.prediction_speed_sigma_mps = 15.0;
    c.road_sigma_m = 0.0;
    c.road_gate_chi2 = 2.71;
    return c;
}

bool config_valid(const ut_solver_config &c) {
    auto in = [](double v, double lo, double hi) { return finite(v) && v >= lo && v <= hi; };
    if (c.modes == 0 || c.modes > UT_MODES_ALL) return false;
    if (!in(c.elevation_mask_deg, 0.0, 90.0) || c.elevation_mask_deg >= 90.0) return false;
    if (!in(c.sigma0_m, 0.0, 1e6) || c.sigma0_m <= 0.0) return false;
    if (!in(c.min_weight_elevation_deg, 0.0, 90.0) || c.min_weight_elevation_deg <= 0.0) return false;
    if (!finite(c.cn0_ref_dbhz) || !in(c.cn0_max_penalty_db, 0.0, 60.0)) return false;
    if (!in(c.iono_sigma_m, 0.0, 1e3)) return false;
    if (c.klobuchar_valid)
        for (int k = 0; k < 4; ++k)
            if (!finite(c.klobuchar_alpha[k]) || !finite(c.klobuchar_beta[k])) return false;
    if (c.max_iterations < 1 || c.max_iterations > 100) return false;
    if (!in(c.convergence_m, 0.0, 10.0) || c.convergence_m <= 0.0) return false;
    if (c.reclassify_iterations < 0 || c.reclassify_iterations > 100) return false;
    if (!in(c.antenna_height_m, 0.0, 10.0)) return false;
    if (!in(c.match_radius_m, 0.0, 1e5) || c.match_radius_m <= 0.0) return false;
    if (enum_value(c.prob_form) != UT_PROB_RAMP && enum_value(c.prob_form) != UT_PROB_NORMAL_CDF)
        return false;
    if (!in(c.ramp_width_los_deg, 0.0, 90.0) || c.ramp_width_los_deg <= 0.0) return false;
    if (!in(c.ramp_width_reflection_deg, 0.0, 90.0) || c.ramp_width_reflection_deg <= 0.0) return false;
    if (!in(c.cdf_min_sigma_deg, 0.0, 90.0) || c.cdf_min_sigma_deg <= 0.0) return false;
    if (!in(c.lateral_sigma_m, 0.0, 1e3)) return false;
    if (!in(c.blocked_extra_path_mean_m, 0.0, 1e4)) return false;
    if (!in(c.blocked_extra_path_sigma_m, 0.0, 1e4) || c.blocked_extra_path_sigma_m <= 0.0) return false;
    if (enum_value(c.mixture) != UT_MIXTURE_CLOSED_FORM && enum_value(c.mixture) != UT_MIXTURE_ENUMERATION)
        return false;
    if (!in(c.prune_weight, 0.0, 1.0) || c.prune_weight >= 1.0) return false;
    if (c.max_hypotheses < 1) return false;
    if (!in(c.k_hpl, 0.0, 100.0) || c.k_hpl <= 0.0) return false;
    if (!in(c.k_vpl, 0.0, 100.0) || c.k_vpl <= 0.0) return false;
    if (!in(c.k_utpl, 0.0, 100.0) || c.k_utpl <= 0.0) return false;
    if (!in(c.street_azimuth_sigma_deg, 0.0, 180.0)) return false;
    if (!in(c.prior_floor, 0.0, 0.5) || c.prior_floor >= 0.5) return false;
    if (!finite(c.cn0_los_zenith_dbhz) || !in(c.cn0_los_rolloff_db, 0.0, 60.0)) return false;
    if (!in(c.cn0_sigma_db, 0.0, 60.0) || c.cn0_sigma_db <= 0.0) return false;
    if (!in(c.cn0_reflection_loss_db, 0.0, 60.0)) return false;
    if (!in(c.residual_sigma_scale, 1.0, 1e3)) return false;
    if (!in(c.cn0_ref_prior_weight, 0.0, 1e9) || c.cn0_ref_prior_weight <= 0.0) return false;
    if (!in(c.cn0_ref_quantile, 0.0, 1.0) || c.cn0_ref_quantile <= 0.0 || c.cn0_ref_quantile >= 1.0)
        return false;
    if (!in(c.cn0_ref_time_constant_s, 0.0, 1e9) || c.cn0_ref_time_constant_s <= 0.0) return false;
    if (!in(c.cn0_ref_los_threshold, 0.0, 1.0) || c.cn0_ref_los_threshold <= 0.0) return false;
    if (!in(c.cn0_prior_max_log_ratio, 0.0, 6.0)) return false;
    if (!in(c.persistence_weight, 0.0, 1.0) || c.persistence_weight >= 1.0) return false;
    if (!in(c.persistence_time_constant_s, 0.0, 1e9) || c.persistence_time_constant_s <= 0.0) return false;
    if (!in(c.persistence_max_gap_s, 0.0, 1e9) || c.persistence_max_gap_s <= 0.0) return false;
    if (!in(c.persistence_max_turn_deg, 0.0, 90.0) || c.persistence_max_turn_deg <= 0.0) return false;
    if (enum_value(c.state_decision) != UT_DECISION_EVIDENCE &&
        enum_value(c.state_decision) != UT_DECISION_GEOMETRY)
        return false;
    if (c.max_exclusions < 0 || c.max_exclusions > 8) return false;
    auto prob = [&](double v, double lo, double hi) { return in(v, lo, hi) && v > 0.0; };
    if (!prob(c.false_alarm_prob, 0.0, 0.1) || !prob(c.integrity_risk_h_prob, 0.0, 0.1) ||
        !prob(c.integrity_risk_v_prob, 0.0, 0.1) || !in(c.sat_fault_prob, 1e-9, 0.1) ||
        !in(c.nlos_fault_prob, 0.0, 0.5) || !prob(c.max_unmonitored_prob, 0.0, 0.1))
        return false;
    if (!in(c.carrier_smoothing_window_s, 0.0, 1e6) || c.carrier_smoothing_window_s <= 0.0) return false;
    if (!in(c.carrier_slip_threshold_m, 0.0, 1e6) || c.carrier_slip_threshold_m <= 0.0) return false;
    if (!in(c.range_rate_sigma_mps, 0.0, 1e3) || c.range_rate_sigma_mps <= 0.0) return false;
    if (!in(c.prediction_accel_sigma_mps2, 0.0, 1e3) || !in(c.prediction_speed_sigma_mps, 0.0, 1e4))
        return false;
    if (!in(c.road_sigma_m, 0.0, 1e3) || !in(c.road_gate_chi2, 0.0, 1e6) || c.road_gate_chi2 <= 0.0) return false;
    return true;
}

}  // namespace ut::solver
