/* A C-only project outside the tree, built against the installed SDK (CMake package or
 * pkg-config): opens a map, creates a solver, solves an epoch of exact ranges to a known
 * position and checks every status and the answer. Usage: consumer MAP.gpkg */
#include <urbantrench/ut.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

#define PI 3.14159265358979323846

static int failures = 0;
#define CHECK(cond)                                                        \
    do {                                                                   \
        if (!(cond)) {                                                     \
            fprintf(stderr, "consumer: %s:%d: %s\n", __FILE__, __LINE__, #cond); \
            ++failures;                                                    \
        }                                                                  \
    } while (0)

/* The street of tests/package/make_map.cpp: arc 1 runs east-west through this point. */
static const double kLatDeg = 48.8566, kLonDeg = 2.3522, kHeightM = 35.0;

static void geodetic_to_ecef(double lat_deg, double lon_deg, double h_m, double out[3]) {
    const double a = 6378137.0, f = 1.0 / 298.257223563, e2 = f * (2.0 - f);
    const double lat = lat_deg * PI / 180.0, lon = lon_deg * PI / 180.0;
    const double n = a / sqrt(1.0 - e2 * sin(lat) * sin(lat));
    out[0] = (n + h_m) * cos(lat) * cos(lon);
    out[1] = (n + h_m) * cos(lat) * sin(lon);
    out[2] = (n * (1.0 - e2) + h_m) * sin(lat);
}

/* Satellites 20,200 km from the antenna at these azimuths and elevations, two constellations;
   the pseudorange is the geometric range plus a clock per constellation. The position is at
   transmission in the Earth-fixed frame of that instant (the Earth turns during the flight). */
static void fill_epoch(ut_epoch *e, const double truth_ecef[3]) {
    static const struct { ut_constellation con; int prn; double az_deg, el_deg; } sky[] = {
        {UT_CONSTELLATION_GPS, 3, 10.0, 75.0},    {UT_CONSTELLATION_GPS, 7, 95.0, 40.0},
        {UT_CONSTELLATION_GPS, 12, 180.0, 55.0},  {UT_CONSTELLATION_GPS, 19, 270.0, 35.0},
        {UT_CONSTELLATION_GPS, 24, 300.0, 62.0},  {UT_CONSTELLATION_GALILEO, 4, 45.0, 30.0},
        {UT_CONSTELLATION_GALILEO, 11, 135.0, 65.0}, {UT_CONSTELLATION_GALILEO, 26, 225.0, 28.0},
        {UT_CONSTELLATION_GALILEO, 30, 80.0, 20.0},
    };
    const double lat = kLatDeg * PI / 180.0, lon = kLonDeg * PI / 180.0;
    size_t i;
    CHECK(ut_epoch_init(e, sizeof *e) == UT_OK);
    CHECK(e->struct_size == sizeof *e);
    e->gps_week = 2300;
    e->tow_s = 388800.0;
    e->rough_lat_deg = kLatDeg + 0.0001; /* about 11 m north of the truth */
    e->rough_lon_deg = kLonDeg - 0.0001;
    e->rough_height_m = kHeightM + 5.0;
    e->heading_deg = 90.0; /* driving east along the street */
    e->num_satellites = sizeof sky / sizeof sky[0];
    for (i = 0; i < e->num_satellites; ++i) {
        const double az = sky[i].az_deg * PI / 180.0, el = sky[i].el_deg * PI / 180.0;
        const double east = cos(el) * sin(az), north = cos(el) * cos(az), up = sin(el);
        const double ux = -sin(lon) * east - sin(lat) * cos(lon) * north + cos(lat) * cos(lon) * up;
        const double uy = cos(lon) * east - sin(lat) * sin(lon) * north + cos(lat) * sin(lon) * up;
        const double uz = cos(lat) * north + sin(lat) * up;
        const double range_m = 20200e3;
        const double theta = 7.2921151467e-5 * range_m / 299792458.0;
        const double sx = truth_ecef[0] + range_m * ux, sy = truth_ecef[1] + range_m * uy;
        ut_satellite_obs *o = &e->sats[i];
        o->constellation = sky[i].con;
        o->prn = sky[i].prn;
        o->sat_ecef_m[0] = cos(theta) * sx - sin(theta) * sy;
        o->sat_ecef_m[1] = sin(theta) * sx + cos(theta) * sy;
        o->sat_ecef_m[2] = truth_ecef[2] + range_m * uz;
        o->pseudorange_m = range_m + (o->constellation == UT_CONSTELLATION_GPS ? 120.0 : -35.0);
        o->cn0_dbhz = 44.0 + 4.0 * sin(el);
        o->iono_corrected = 1;
        o->tropo_corrected = 1;
        /* sigma_m stays NaN (ut_epoch_init): the solver's weight model */
    }
}

static ut_epoch epoch; /* large: static, reused, no allocation per epoch */
static ut_result result;

int main(int argc, char **argv) {
    ut_map *map = NULL;
    ut_map_info info;
    ut_match match;
    ut_solver_config config;
    ut_solver *solver = NULL;
    static ut_gnss_measurement_corrections corr;
    double truth[3];
    int m;
    ut_status st;

    if (argc != 2) {
        fprintf(stderr, "usage: consumer MAP.gpkg\n");
        return 2;
    }
    /* The library under this program is the one its header describes. */
    CHECK(ut_version_number() == UT_VERSION_NUMBER);
    CHECK(ut_version_number() / 1000000 == UT_VERSION_MAJOR);

    CHECK(ut_map_open(NULL, &map) == UT_ERR_NULL_ARGUMENT && map == NULL);
    CHECK(ut_map_open("/nonexistent/street.gpkg", &map) == UT_ERR_MAP_NOT_FOUND && map == NULL);
    st = ut_map_open(argv[1], &map);
    if (st != UT_OK) {
        fprintf(stderr, "consumer: ut_map_open(%s): %s\n", argv[1], ut_status_str(st));
        return 1;
    }
    CHECK(ut_map_info_get(map, &info) == UT_OK);
    CHECK(info.num_arcs == 2);
    CHECK(ut_map_match(map, kLatDeg + 0.00005, kLonDeg, 90.0, 30.0, &match) == UT_OK);
    CHECK(match.arc_id == 1 && match.source_id == 1001);
    CHECK(fabs(match.distance_m - 5.56) < 0.05); /* 0.00005 deg of latitude */
    CHECK(ut_map_match(map, kLatDeg - 0.01, kLonDeg, 90.0, 30.0, &match) == UT_ERR_MAP_NO_ARC_NEAR);

    CHECK(ut_solver_config_init(&config, sizeof config) == UT_OK);
    config.modes = UT_MODES_ALL;
    config.struct_size = 0; /* a struct of no known version */
    CHECK(ut_solver_create(&config, map, &solver) == UT_ERR_STRUCT_VERSION && solver == NULL);
    config.struct_size = sizeof config;
    st = ut_solver_create(&config, map, &solver);
    if (st != UT_OK) {
        fprintf(stderr, "consumer: ut_solver_create: %s\n", ut_status_str(st));
        ut_map_close(map);
        return 1;
    }

    geodetic_to_ecef(kLatDeg, kLonDeg, kHeightM, truth);
    fill_epoch(&epoch, truth);
    CHECK(ut_solve(NULL, &epoch, &result) == UT_ERR_NULL_ARGUMENT);
    epoch.struct_size = 0;
    CHECK(ut_solve(solver, &epoch, &result) == UT_ERR_STRUCT_VERSION);
    CHECK(result.solutions[UT_MODE_STANDARD].status == UT_ERR_STRUCT_VERSION);
    epoch.struct_size = sizeof epoch;

    st = ut_solve(solver, &epoch, &result);
    if (st != UT_OK) fprintf(stderr, "consumer: ut_solve: %s\n", ut_status_str(st));
    CHECK(st == UT_OK);
    CHECK(result.has_street && !result.street_from_override && result.street.arc_id == 1);
    for (m = 0; m < UT_NUM_MODES; ++m) {
        const ut_solution *s = &result.solutions[m];
        const double d[3] = {s->ecef_m[0] - truth[0], s->ecef_m[1] - truth[1], s->ecef_m[2] - truth[2]};
        const double err_m = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        printf("mode %d: %s, %d satellites, error %.4f m, HPL %.2f m, UTPL-H %.2f m\n", m,
               ut_status_str(s->status), s->num_used, err_m, s->hpl_m, s->utpl_h_m);
        CHECK(s->status == UT_OK);
        CHECK(s->num_used == (int)epoch.num_satellites);
        /* Exact ranges and every satellite in line of sight: the truth, to round-off for the
           single-state modes; the probabilistic mixture keeps a little NLOS mass (the prior
           floor's BLOCKED share after the residuals, about 1 %, times its 34.7 m mean). */
        CHECK(err_m < (m == UT_MODE_PROBABILISTIC ? 0.5 : 0.001));
        CHECK(s->hpl_m > 0.0 && s->utpl_h_m > 0.0);
    }
    CHECK(ut_result_to_measurement_corrections(&result, UT_MODE_PROBABILISTIC, &corr) == UT_OK);
    CHECK(corr.num_satellites == epoch.num_satellites);
    CHECK(corr.has_environment_bearing && fabs(corr.environment_bearing_degrees - 90.0) < 1.0);
    CHECK(ut_result_to_measurement_corrections(&result, 7, &corr) == UT_ERR_INVALID_MODE);

    ut_solver_destroy(solver);
    ut_map_close(map);

    /* The same street from the caller's own storage, no file: the same match and solution. */
    {
        const double street[] = {kLonDeg - 0.002, kLatDeg, kLonDeg + 0.002, kLatDeg};
        ut_arc arc;
        ut_result from_file = result;
        memset(&arc, 0, sizeof arc);
        arc.arc_id = 1;
        arc.source_id = 1001;
        arc.trench.w_left_m = arc.trench.w_right_m = 10.0;
        arc.trench.h_left_m = arc.trench.h_right_m = 2.0;
        arc.coverage_left = 0.9;
        arc.coverage_right = 0.8;
        arc.w_left_spread_m = 0.5;
        arc.w_right_spread_m = 0.6;
        arc.h_left_spread_m = 1.5;
        arc.h_right_spread_m = 2.5;
        arc.lon_lat_deg = street;
        arc.num_vertices = 2;
        map = NULL;
        CHECK(ut_map_from_arcs(&arc, 1, &map) == UT_OK);
        CHECK(ut_solver_create(&config, map, &solver) == UT_OK);
        CHECK(ut_solve(solver, &epoch, &result) == UT_OK);
        CHECK(result.street.arc_id == 1);
        for (m = 0; m < UT_NUM_MODES; ++m)
            CHECK(fabs(result.solutions[m].lat_deg - from_file.solutions[m].lat_deg) < 1e-9 &&
                  fabs(result.solutions[m].lon_deg - from_file.solutions[m].lon_deg) < 1e-9);
        ut_solver_destroy(solver);
        ut_map_close(map);
    }
    if (failures) return 1;
    printf("consumer linked UrbanTrench %s (%d): map, solver and epoch ok\n", ut_version(), (int)ut_version_number());
    return 0;
}
