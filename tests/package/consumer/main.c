/* A project outside the tree, built against the installed SDK. */
#include <urbantrench/ut.h>

#include <math.h>
#include <stdio.h>

int main(void) {
    const ut_trench street = {8.0, 8.0, 16.0, 16.0};
    ut_classification c;
    /* Satellite on the right at 45 deg: one reflection on the left facade, 2*8*cos(45) m. */
    if (ut_classify(&street, 0.0, 0.0, 0.0, 90.0, 45.0, &c) != UT_OK) return 1;
    if (c.path != UT_PATH_ONE_REFLECTION || fabs(c.extra_path_m - 11.313708498984761) > 1e-9) return 1;
    printf("consumer linked UrbanTrench %s: extra path %.3f m\n", ut_version(), c.extra_path_m);
    return 0;
}
