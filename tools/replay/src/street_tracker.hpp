// Map matching that survives a rough fix tens of metres off: every arc within reach of the
// rough fix is a candidate street; each is tried by solving the epoch on it (the epoch's
// street override) and scored by how well it explains the measurements, and a causal
// forward filter over the candidates (an HMM with cheap stays, cheaper moves to an arc
// whose end is near, expensive jumps) keeps the choice continuous along the drive.
// Causal by construction (no future epoch is read), so a receiver could run it as is.
#pragma once

#include <cstdint>
#include <vector>

#include "urbantrench/ut.h"

namespace ut::replay {

struct StreetTrackerConfig {
    double radius_m = 50.0;              // candidates within this of the rough fix
    std::size_t max_candidates = 8;      // best-scored by ut_map_candidates()
    double rough_sigma_m = 25.0;         // prior spread of the rough fix around the truth
    double likelihood_weight = 0.2;      // tempering: residuals of successive epochs are correlated
    double stay_log = 0.0;               // log transition weights (nats)
    double near_end_log = -2.0;          // to another arc where the previous one ends (a junction)
    double jump_log = -6.0;              // to any other arc
    double near_end_m = 20.0;            // "where it ends": within this of either end
    double outside_sigma_m = 2.0;        // penalty scale of a solution outside the facades
    double heading_penalty_per_m = 1.0;  // nats per metre of the map score's heading penalty
};

class StreetTracker {
  public:
    explicit StreetTracker(StreetTrackerConfig cfg = {}) : cfg_(cfg) {}

    // Solves *epoch (rough fix and heading set, street override unused) on every candidate
    // arc with `solver`, scores each by score_mode's log-likelihood (ut_solution), and writes
    // the chosen candidate's result to *result. Without any
    // candidate it solves once with the solver's own matching. Returns the status of the
    // chosen solve. *epoch is restored (no override) on return.
    ut_status solve(const ut_map *map, ut_solver *solver, ut_mode score_mode, ut_epoch *epoch,
                    ut_result *result);

    std::int64_t current_arc() const { return current_arc_; }
    long switches() const { return switches_; }

  private:
    struct State {
        std::int64_t arc_id;
        double log_score;
        ut_match match;  // its candidate at the last epoch
    };
    StreetTrackerConfig cfg_;
    // Working storage kept across epochs, so that an epoch allocates nothing once the
    // buffers have grown to the candidate count.
    std::vector<State> states_, next_;  // one per arc: the last epoch's, this epoch's
    std::vector<ut_match> candidates_;
    std::vector<ut_result> results_;
    std::vector<double> score_;
    std::vector<ut_status> status_;
    std::int64_t current_arc_ = -1;
    long switches_ = 0;
};

}  // namespace ut::replay
