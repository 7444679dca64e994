#include "street_tracker.hpp"

#include <cmath>
#include <cstring>
#include <limits>

#include "core/angles.hpp"

namespace ut::replay {

namespace {

constexpr double kMetresPerDegLat = 111132.0;

// Signed distance of (lat, lon) to the left of the candidate's axis, metres; the
// distances are tens of metres, where a flat local frame is exact to millimetres.
double lateral_of(const ut_match &m, double lat_deg, double lon_deg) {
    const double de =
        (lon_deg - m.matched_lon_deg) * kMetresPerDegLat * std::cos(m.matched_lat_deg * kRadPerDeg);
    const double dn = (lat_deg - m.matched_lat_deg) * kMetresPerDegLat;
    double sa = 0.0, ca = 0.0;
    sincos_deg(m.street_azimuth_deg, &sa, &ca);
    return -ca * de + sa * dn;
}

bool near_an_end(const ut_match &m, double within_m) {
    return m.along_track_m <= within_m || m.arc_length_m - m.along_track_m <= within_m;
}

}  // namespace

ut_status StreetTracker::solve(const ut_map *map, ut_solver *solver, ut_mode score_mode, ut_epoch *epoch,
                               ut_result *result) {
    epoch->use_street_override = 0;
    candidates_.resize(cfg_.max_candidates);
    std::size_t count = 0;
    const ut_status cs =
        map ? ut_map_candidates(map, epoch->rough_lat_deg, epoch->rough_lon_deg, epoch->heading_deg,
                                cfg_.radius_m, candidates_.data(), candidates_.size(), &count)
            : UT_ERR_NO_MAP;
    if (cs != UT_OK || count == 0) {
        states_.clear();
        current_arc_ = -1;
        return ut_solve(solver, epoch, result);
    }
    if (results_.size() < count) results_.resize(count);
    const double neg_inf = -std::numeric_limits<double>::infinity();
    score_.assign(count, neg_inf);
    status_.assign(count, UT_OK);
    next_.clear();
    double best = neg_inf;
    std::size_t chosen = 0;
    for (std::size_t k = 0; k < count; ++k) {
        const ut_match &c = candidates_[k];
        epoch->use_street_override = 1;
        epoch->street_override = c;
        std::memset(&results_[k], 0, sizeof(ut_result));
        status_[k] = ut_solve(solver, epoch, &results_[k]);
        const ut_solution &sol = results_[k].solutions[score_mode];
        if (sol.status != UT_OK || !std::isfinite(sol.log_likelihood)) continue;
        double obs = cfg_.likelihood_weight * sol.log_likelihood;
        obs -= 0.5 * (c.distance_m / cfg_.rough_sigma_m) * (c.distance_m / cfg_.rough_sigma_m);
        obs -= cfg_.heading_penalty_per_m * (c.score - c.distance_m);
        const double lat = lateral_of(c, sol.lat_deg, sol.lon_deg);
        const double excess = lat > c.trench.w_left_m     ? lat - c.trench.w_left_m
                              : lat < -c.trench.w_right_m ? -c.trench.w_right_m - lat
                                                          : 0.0;
        obs -= 0.5 * (excess / cfg_.outside_sigma_m) * (excess / cfg_.outside_sigma_m);
        // Forward step: the best way to arrive at this arc from the last epoch's arcs.
        double arrive = states_.empty() ? 0.0 : neg_inf;
        for (const State &from : states_) {
            const double t = from.arc_id == c.arc_id ? cfg_.stay_log
                             : (near_an_end(from.match, cfg_.near_end_m) || near_an_end(c, cfg_.near_end_m))
                                 ? cfg_.near_end_log
                                 : cfg_.jump_log;
            arrive = std::fmax(arrive, from.log_score + t);
        }
        score_[k] = obs + arrive;
        // One state per arc: its best-scored candidate.
        State *same = nullptr;
        for (State &n : next_)
            if (n.arc_id == c.arc_id) same = &n;
        if (same == nullptr)
            next_.push_back(State{c.arc_id, score_[k], c});
        else if (same->log_score < score_[k])
            *same = State{c.arc_id, score_[k], c};
        if (score_[k] > best) best = score_[k], chosen = k;
    }
    epoch->use_street_override = 0;
    if (!std::isfinite(best)) {  // no candidate solved: fall back on the solver's own match
        states_.clear();
        current_arc_ = -1;
        return ut_solve(solver, epoch, result);
    }
    for (State &n : next_) n.log_score -= best;
    states_.swap(next_);
    const std::int64_t arc = candidates_[chosen].arc_id;
    if (current_arc_ >= 0 && arc != current_arc_) ++switches_;
    current_arc_ = arc;
    std::memcpy(result, &results_[chosen], sizeof(ut_result));
    return status_[chosen];
}

}  // namespace ut::replay
