/* Compiles ut.h as C99 and exercises the trench call from C. */
#include "urbantrench/ut.h"

#include <math.h>
#include <stdio.h>

int main(void) {
    const ut_trench trench = {10.0, 10.0, 20.0, 20.0};
    ut_classification c;
    ut_status s = ut_classify(&trench, 0.0, 0.0, 0.0, 90.0, 45.0, &c);
    if (s != UT_OK) {
        fprintf(stderr, "ut_classify: %s\n", ut_status_str(s));
        return 1;
    }
    /* One reflection on the left facade: d1 = 2 * 10 m * cos(45 deg). */
    if (c.path != UT_PATH_ONE_REFLECTION || c.reflecting_side != 1 ||
        fabs(c.extra_path_m - 14.142135623730951) > 1e-9) {
        fprintf(stderr, "unexpected classification %d %.12f\n", (int)c.path, c.extra_path_m);
        return 1;
    }
    if (ut_classify(NULL, 0.0, 0.0, 0.0, 90.0, 45.0, &c) != UT_ERR_NULL_ARGUMENT) return 1;
    printf("ut.h compiles as C99; SDK %s\n", ut_version());
    return 0;
}
