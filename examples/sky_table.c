/*
 * The SDK's smallest use: classify every satellite of a sky for one street.
 * The sky is a fixed sample (GPS, 12 satellites); the street runs 30 deg east of north,
 * 9 m to the left facade (21 m high) and 11 m to the right one (15 m high).
 */
#include <math.h>
#include <stdio.h>

#include "urbantrench/ut.h"

struct sample_sat {
    const char *id;
    double azimuth_deg;
    double elevation_deg;
};

static const char *path_name(ut_path p) {
    switch (p) {
        case UT_PATH_LOS:
            return "LOS";
        case UT_PATH_ONE_REFLECTION:
            return "1 reflection";
        case UT_PATH_TWO_REFLECTIONS:
            return "2 reflections";
        case UT_PATH_BLOCKED:
            return "blocked";
    }
    return "?";
}

int main(void) {
    const ut_trench street = {9.0, 11.0, 21.0, 15.0};
    const double street_azimuth_deg = 30.0, antenna_height_m = 1.5, lateral_offset_m = -1.75;
    static const struct sample_sat sky[] = {
        {"G02", 45.0, 72.0},  {"G05", 210.0, 64.0}, {"G06", 300.0, 12.0}, {"G09", 128.0, 38.0},
        {"G12", 95.0, 25.0},  {"G13", 33.0, 20.0},  {"G15", 265.0, 48.0}, {"G17", 160.0, 8.0},
        {"G19", 340.0, 55.0}, {"G24", 240.0, 31.0}, {"G25", 118.0, 52.0}, {"G29", 285.0, 28.0},
    };
    size_t i;

    printf("UrbanTrench %s: one street, one sky\n", ut_version());
    printf("street azimuth %.1f deg; left facade %.1f m away, %.1f m high; right %.1f m, %.1f m\n",
           street_azimuth_deg, street.w_left_m, street.h_left_m, street.w_right_m, street.h_right_m);
    printf("antenna %.2f m above the road, %.2f m right of the centreline\n\n", antenna_height_m,
           -lateral_offset_m);
    printf("%-4s %7s %7s %6s  %-14s %10s %9s %9s %5s\n", "sat", "az_deg", "el_deg", "side", "path", "extra_m",
           "el01_deg", "el12_deg", "bounce");
    printf("---- ------- ------- ------  -------------- ---------- --------- --------- ------\n");
    for (i = 0; i < sizeof sky / sizeof sky[0]; ++i) {
        ut_classification c;
        const ut_status s = ut_classify(&street, street_azimuth_deg, antenna_height_m, lateral_offset_m,
                                        sky[i].azimuth_deg, sky[i].elevation_deg, &c);
        const double beta_rad = (sky[i].azimuth_deg - street_azimuth_deg) * 3.14159265358979323846 / 180.0;
        if (s != UT_OK) {
            fprintf(stderr, "%s: %s\n", sky[i].id, ut_status_str(s));
            return 1;
        }
        printf("%-4s %7.1f %7.1f %6s  %-14s ", sky[i].id, sky[i].azimuth_deg, sky[i].elevation_deg,
               sin(beta_rad) > 0 ? "right" : "left", path_name(c.path));
        if (isnan(c.extra_path_m)) {
            printf("%10s", "-");
        } else {
            printf("%10.2f", c.extra_path_m);
        }
        printf(" %9.1f %9.1f %6s\n", c.el_los_deg, c.el_one_reflection_deg,
               c.reflecting_side > 0 ? "left" : (c.reflecting_side < 0 ? "right" : "-"));
    }
    return 0;
}
