/* Prints sizeof of every public struct of ut.h, one "name bytes" line each. Built twice by
 * tests/abi/CMakeLists.txt, with and without -fshort-enums; check_sizes.cmake compares the
 * two outputs with each other and with the sizes documented in ut.h. Needs no library. */
#include "urbantrench/ut.h"

#include <stddef.h>
#include <stdio.h>

#define UT_PRINT_SIZE(type) printf("%s %lu\n", #type, (unsigned long)sizeof(type))

int main(void) {
    /* struct_size is the first field of the versioned structs; the newest sizes are theirs, and each
       version's fields start where the previous one ended. */
    if (offsetof(ut_solver_config, struct_size) != 0 || offsetof(ut_epoch, struct_size) != 0) return 1;
    if (sizeof(ut_solver_config) != UT_SOLVER_CONFIG_SIZE_V3 || sizeof(ut_epoch) != UT_EPOCH_SIZE_V2) return 2;
    if (offsetof(ut_solver_config, velocity_estimation) != UT_SOLVER_CONFIG_SIZE_V1 ||
        offsetof(ut_solver_config, road_sigma_m) != UT_SOLVER_CONFIG_SIZE_V2 ||
        offsetof(ut_epoch, motion) != UT_EPOCH_SIZE_V1)
        return 4;
    /* Every enum-valued type is a 4-byte integer whatever the enum size. */
    if (sizeof(ut_status) != 4 || sizeof(ut_path) != 4 || sizeof(ut_mode) != 4 ||
        sizeof(ut_constellation) != 4 || sizeof(ut_sat_use) != 4 || sizeof(ut_prob_form) != 4 ||
        sizeof(ut_state_decision) != 4 || sizeof(ut_mixture_method) != 4)
        return 3;
    UT_PRINT_SIZE(ut_trench);
    UT_PRINT_SIZE(ut_classification);
    UT_PRINT_SIZE(ut_map_info);
    UT_PRINT_SIZE(ut_match);
    UT_PRINT_SIZE(ut_arc);
    UT_PRINT_SIZE(ut_map_region);
    UT_PRINT_SIZE(ut_solver_config);
    UT_PRINT_SIZE(ut_satellite_obs);
    UT_PRINT_SIZE(ut_satellite_motion);
    UT_PRINT_SIZE(ut_epoch);
    UT_PRINT_SIZE(ut_prediction);
    UT_PRINT_SIZE(ut_facade);
    UT_PRINT_SIZE(ut_opening);
    UT_PRINT_SIZE(ut_sat_result);
    UT_PRINT_SIZE(ut_integrity);
    UT_PRINT_SIZE(ut_solution);
    UT_PRINT_SIZE(ut_result);
    UT_PRINT_SIZE(ut_cn0_reference);
    UT_PRINT_SIZE(ut_gnss_reflecting_plane);
    UT_PRINT_SIZE(ut_gnss_single_sat_correction);
    UT_PRINT_SIZE(ut_gnss_measurement_corrections);
    /* The enums themselves do change size with -fshort-enums: proof that the flag took effect. */
    printf("enum_ut_path_code %lu\n", (unsigned long)sizeof(ut_path_code));
    return 0;
}
