#include "integrity/fde.hpp"

namespace ut::integrity {

Outcome solve_with_fde(Problem &problem, const Settings &settings, int max_exclusions, Workspace *ws) {
    Outcome o;
    for (;;) {
        o.status = problem.solve();
        if (o.status != UT_OK) return o;
        if (!monitor(problem.rows(), problem.enu(), settings, ws, &o.monitor)) {
            o.status = UT_ERR_COVARIANCE_NOT_FINITE;
            return o;
        }
        const bool detected = !o.monitor.test_passed || o.monitor.separation_detected;
        if (!detected) return o;
        if (o.num_excluded >= max_exclusions || o.monitor.exclusion_candidate < 0) {
            o.failed = true;
            return o;
        }
        problem.exclude_row(o.monitor.exclusion_candidate);
        ++o.num_excluded;
    }
}

}  // namespace ut::integrity
