/*
 * A firmware-style epoch loop in C: one solver created at start-up, one caller-owned epoch
 * and result reused for every epoch, nothing allocated per epoch.
 *
 * The "receiver" here is a tiny built-in sky (8 GPS + Galileo satellites over a street
 * running 35 deg east of north, 18 m wide, facades 22 m and 18 m high), replayed for five
 * epochs. A real integration fills ut_epoch from its measurement engine instead, and
 * passes a map (ut_map_open) instead of the street override.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "urbantrench/ut.h"

#define PI 3.14159265358979323846

/* Satellites by azimuth/elevation (deg), placed 20,200 km up along that direction. */
struct sky_sat {
    ut_constellation constellation;
    int prn;
    double azimuth_deg, elevation_deg;
};

static const struct sky_sat sky[] = {
    {UT_CONSTELLATION_GPS, 3, 40.0, 75.0},       {UT_CONSTELLATION_GPS, 7, 215.0, 62.0},
    {UT_CONSTELLATION_GPS, 11, 120.0, 48.0},     {UT_CONSTELLATION_GPS, 19, 300.0, 55.0},
    {UT_CONSTELLATION_GPS, 24, 30.0, 20.0},      {UT_CONSTELLATION_GALILEO, 5, 160.0, 35.0},
    {UT_CONSTELLATION_GALILEO, 12, 250.0, 28.0}, {UT_CONSTELLATION_GALILEO, 26, 80.0, 66.0},
};

static void geodetic_to_ecef(double lat_deg, double lon_deg, double h_m, double out[3]) {
    const double a = 6378137.0, f = 1.0 / 298.257223563, e2 = f * (2.0 - f);
    const double lat = lat_deg * PI / 180.0, lon = lon_deg * PI / 180.0;
    const double n = a / sqrt(1.0 - e2 * sin(lat) * sin(lat));
    out[0] = (n + h_m) * cos(lat) * cos(lon);
    out[1] = (n + h_m) * cos(lat) * sin(lon);
    out[2] = (n * (1.0 - e2) + h_m) * sin(lat);
}

/* Stands in for the receiver: fills the epoch with geometric ranges plus a clock. */
static void read_receiver(int k, double lat_deg, double lon_deg, double h_m, ut_epoch *e) {
    double rx[3];
    const double lat = lat_deg * PI / 180.0, lon = lon_deg * PI / 180.0;
    size_t i;
    geodetic_to_ecef(lat_deg, lon_deg, h_m, rx);
    ut_epoch_init(e, sizeof *e); /* sets struct_size: see "Binary compatibility" in ut.h */
    e->gps_week = 2400;
    e->tow_s = 302400.0 + 0.2 * k;
    e->rough_lat_deg = lat_deg + 0.0001; /* a rough fix ~11 m off */
    e->rough_lon_deg = lon_deg;
    e->rough_height_m = h_m;
    e->heading_deg = 35.0;
    e->num_satellites = sizeof sky / sizeof sky[0];
    for (i = 0; i < e->num_satellites; ++i) {
        const double az = sky[i].azimuth_deg * PI / 180.0, el = sky[i].elevation_deg * PI / 180.0;
        const double east = cos(el) * sin(az), north = cos(el) * cos(az), up = sin(el);
        /* ENU -> ECEF */
        const double ux = -sin(lon) * east - sin(lat) * cos(lon) * north + cos(lat) * cos(lon) * up;
        const double uy = cos(lon) * east - sin(lat) * sin(lon) * north + cos(lat) * sin(lon) * up;
        const double uz = cos(lat) * north + sin(lat) * up;
        const double range_m = 20200e3;
        ut_satellite_obs *o = &e->sats[i];
        o->constellation = sky[i].constellation;
        o->prn = sky[i].prn;
        /* Where the satellite was at transmission, in the Earth-fixed frame of that time:
           the Earth turns by omega * flight time while the signal travels. */
        const double theta = 7.2921151467e-5 * range_m / 299792458.0;
        const double sx = rx[0] + range_m * ux, sy = rx[1] + range_m * uy;
        o->sat_ecef_m[0] = cos(theta) * sx - sin(theta) * sy;
        o->sat_ecef_m[1] = sin(theta) * sx + cos(theta) * sy;
        o->sat_ecef_m[2] = rx[2] + range_m * uz;
        o->pseudorange_m = range_m + (o->constellation == UT_CONSTELLATION_GPS ? 150.0 : -40.0);
        o->sigma_m = NAN; /* let the solver weight by elevation and C/N0 */
        o->cn0_dbhz = 30.0 + 20.0 * sin(el);
        o->iono_corrected = 1;
        o->tropo_corrected = 1;
    }
    /* The street under the fix, as a map match would give it. */
    e->use_street_override = 1;
    memset(&e->street_override, 0, sizeof e->street_override);
    e->street_override.trench.w_left_m = 8.0;
    e->street_override.trench.w_right_m = 10.0;
    e->street_override.trench.h_left_m = 22.0;
    e->street_override.trench.h_right_m = 18.0;
    e->street_override.street_azimuth_deg = 35.0;
    e->street_override.matched_lat_deg = lat_deg;
    e->street_override.matched_lon_deg = lon_deg;
}

static ut_epoch epoch; /* caller-owned, reused: no allocation per epoch */
static ut_result result;

int main(void) {
    ut_solver *solver = NULL;
    ut_solver_config config = ut_solver_config_default();
    ut_status st;
    int k;
    config.modes = UT_MODES_ALL;
    st = ut_solver_create(&config, NULL, &solver);
    if (st != UT_OK) {
        fprintf(stderr, "ut_solver_create: %s\n", ut_status_str(st));
        return 1;
    }
    for (k = 0; k < 5; ++k) {
        const ut_solution *std_sol, *prob;
        read_receiver(k, 47.2184, -1.5536, 52.0, &epoch);
        st = ut_solve(solver, &epoch, &result);
        if (st != UT_OK) fprintf(stderr, "epoch %d: %s (per-mode statuses follow)\n", k, ut_status_str(st));
        std_sol = &result.solutions[UT_MODE_STANDARD];
        prob = &result.solutions[UT_MODE_PROBABILISTIC];
        if (std_sol->status != UT_OK || prob->status != UT_OK) {
            fprintf(stderr, "epoch %d: standard %s, probabilistic %s\n", k, ut_status_str(std_sol->status),
                    ut_status_str(prob->status));
            ut_solver_destroy(solver);
            return 1;
        }
        printf("epoch %d  standard %.7f %.7f HPL %.1f m | probabilistic %.7f %.7f UTPL-H %.1f m, %d sats\n",
               k, std_sol->lat_deg, std_sol->lon_deg, std_sol->hpl_m, prob->lat_deg, prob->lon_deg,
               prob->utpl_h_m, prob->num_used);
    }
    {
        size_t i;
        for (i = 0; i < result.num_satellites; ++i) {
            const ut_sat_result *s = &result.sats[i];
            printf("  sat %d/%2d  az %5.1f el %4.1f  P(LOS) %.2f  E[extra] %5.2f m\n", (int)s->constellation,
                   s->prn, s->azimuth_deg, s->elevation_deg, s->prob_los, s->expected_extra_path_m);
        }
    }
    ut_solver_destroy(solver);
    return 0;
}
