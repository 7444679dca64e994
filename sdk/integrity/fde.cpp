#include "integrity/fde.hpp"

namespace ut::integrity {

Outcome solve_with_fde(Problem &problem, const Settings &settings, int max_exclusions, Workspace *ws) {
    Outcome o;
    for (;;) {
        o.status = problem.solve();
        if (o.status != UT_OK) return o;
        const bool may_exclude = o.num_excluded < max_exclusions;
        if (!monitor(problem.rows(), problem.enu(), settings, ws, &o.monitor, may_exclude)) {
            o.status = UT_ERR_COVARIANCE_NOT_FINITE;
            return o;
        }
        if (!will_exclude(o.monitor, may_exclude)) {
            o.failed = !o.monitor.test_passed || o.monitor.separation_detected;
            return o;
        }
        problem.exclude_row(o.monitor.exclusion_candidate);
        ++o.num_excluded;
    }
}

}  // namespace ut::integrity
