// The firmware core has no map reader (no SQLite): the solver gets its street from the
// epoch's street_override. The solver calls ut_map_match() only with a map, and without
// ut_map_open() there is none, so this answer is never seen; it exists for the link.
// A map source for firmware, ut_map_from_arcs(), is issue 13's and not yet in the SDK.
#include "urbantrench/ut.h"

extern "C" ut_status ut_map_match(const ut_map *, double, double, double, double, ut_match *) {
    return UT_ERR_NO_MAP;
}
