/*
 * UrbanTrench: GNSS positioning in city streets with the urban trench model.
 *
 * This header is the manual of the SDK's C API. It compiles as C99 and as C++.
 *
 * Conventions used throughout:
 *  - Units are in the names: _m metres, _deg degrees, _s seconds, _dbhz dB-Hz,
 *    _m2 square metres. Angles at this API are degrees; azimuths are clockwise
 *    from true north in [0, 360) on output and any finite value on input.
 *  - Every function that can fail returns a ut_status; UT_OK (0) is success.
 *    On failure nothing is written through output pointers unless the function
 *    says otherwise.
 *  - A NULL pointer where an object is required returns UT_ERR_NULL_ARGUMENT.
 *  - No function lets a C++ exception escape. After ut_map_open() and
 *    ut_solver_create(), the per-epoch functions allocate no heap memory.
 *  - Geodetic coordinates are WGS84 (EPSG:4326 / ellipsoidal heights); Cartesian
 *    coordinates are WGS84 ECEF in metres.
 */
#ifndef URBANTRENCH_UT_H
#define URBANTRENCH_UT_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define UT_VERSION_MAJOR 0
#define UT_VERSION_MINOR 1
#define UT_VERSION_PATCH 0

/** Version of the SDK as "MAJOR.MINOR.PATCH"; a static string, never NULL. */
const char *ut_version(void);

/* ------------------------------------------------------------------------- */
/* Status codes                                                              */
/* ------------------------------------------------------------------------- */

/**
 * Every failure has its own code, grouped by family:
 *   1xx  invalid argument (the caller passed something outside its range)
 *   2xx  map (opening, layout, matching)
 *   3xx  solve (the epoch cannot produce a position)
 *   9xx  internal (out of memory, a bug caught at the API boundary)
 */
typedef enum ut_status {
    UT_OK = 0,

    /* 1xx: arguments */
    UT_ERR_NULL_ARGUMENT = 100,           /* a required pointer is NULL */
    UT_ERR_NOT_FINITE = 101,              /* a number is NaN or infinite where a finite one is required */
    UT_ERR_WIDTH_NOT_POSITIVE = 102,      /* a trench width is <= 0 */
    UT_ERR_HEIGHT_NEGATIVE = 103,         /* a facade height is < 0 */
    UT_ERR_ELEVATION_OUT_OF_RANGE = 104,  /* a satellite elevation outside [0, 90] deg */
    UT_ERR_ANTENNA_OUTSIDE_TRENCH = 105,  /* lateral offset not strictly inside (-w_right_m, w_left_m) */
    UT_ERR_INVALID_CONFIG = 106,          /* a solver configuration field out of its documented range */
    UT_ERR_LATITUDE_OUT_OF_RANGE = 107,   /* latitude outside [-90, 90] deg */
    UT_ERR_DISTANCE_NOT_POSITIVE = 108,   /* a search distance <= 0 */
    UT_ERR_UNKNOWN_CONSTELLATION = 109,   /* a constellation value outside ut_constellation */
    UT_ERR_INVALID_MODE = 110,            /* a mode value outside ut_mode */

    /* 2xx: map */
    UT_ERR_MAP_NOT_FOUND = 200,           /* the file does not exist or cannot be opened for reading */
    UT_ERR_MAP_NOT_GEOPACKAGE = 201,      /* the file is not an SQLite GeoPackage */
    UT_ERR_MAP_VERSION = 202,             /* the map's layout major version is not supported */
    UT_ERR_MAP_CORRUPT = 203,             /* tables, columns or geometries are missing or malformed */
    UT_ERR_MAP_EMPTY = 204,               /* the map holds no arcs */
    UT_ERR_MAP_NO_ARC_NEAR = 205,         /* no arc within the requested distance */

    /* 3xx: solve */
    UT_ERR_TOO_FEW_SATELLITES = 300,      /* fewer usable satellites than unknowns */
    UT_ERR_TOO_MANY_SATELLITES = 301,     /* num_satellites > UT_MAX_SATELLITES */
    UT_ERR_DUPLICATE_SATELLITE = 302,     /* the same constellation and PRN twice in one epoch */
    UT_ERR_POSITION_NOT_NEAR_EARTH = 303, /* the rough fix or a solution is not within 100 km of the ellipsoid */
    UT_ERR_SATELLITE_NOT_IN_ORBIT = 304,  /* a satellite position is not 10,000-50,000 km from the Earth's centre */
    UT_ERR_ALL_BELOW_HORIZON = 305,       /* every satellite is below the elevation mask */
    UT_ERR_MAP_MISMATCH = 306,            /* a map is attached but no arc matches the rough fix */
    UT_ERR_SINGULAR_GEOMETRY = 307,       /* the normal matrix cannot be inverted */
    UT_ERR_NOT_CONVERGED = 308,           /* the iterations did not converge */
    UT_ERR_NO_MAP = 309,                  /* a map-based mode was requested on a solver without a map */

    /* 9xx: internal */
    UT_ERR_OUT_OF_MEMORY = 900,
    UT_ERR_INTERNAL = 999                 /* an unexpected error inside the SDK (a bug: please report) */
} ut_status;

/** A short English description of status; never NULL ("unknown status" for a value not listed). */
const char *ut_status_str(ut_status status);

/* ------------------------------------------------------------------------- */
/* Trench geometry                                                           */
/* ------------------------------------------------------------------------- */

/**
 * The urban trench of one street: two vertical, infinitely long facades parallel
 * to the street axis. Left and right are relative to the street direction.
 */
typedef struct ut_trench {
    double w_left_m;  /* centreline to left facade, perpendicular, > 0 */
    double w_right_m; /* centreline to right facade, > 0 */
    double h_left_m;  /* left facade height above the road, >= 0 (0: no building) */
    double h_right_m; /* right facade height above the road, >= 0 */
} ut_trench;

/** The signal path the trench model predicts for one satellite. */
typedef enum ut_path {
    UT_PATH_LOS = 0,             /* direct line of sight */
    UT_PATH_ONE_REFLECTION = 1,  /* one specular reflection on the opposite facade */
    UT_PATH_TWO_REFLECTIONS = 2, /* opposite facade, then the satellite-side facade */
    UT_PATH_BLOCKED = 3          /* no modelled path */
} ut_path;

typedef struct ut_classification {
    ut_path path;
    double extra_path_m;          /* 0 for LOS, the geometric extra length for reflections, NaN if blocked */
    double el_los_deg;            /* lowest elevation that is still LOS at this azimuth (el01), [0, 90) */
    double el_one_reflection_deg; /* lowest elevation with a one-reflection path (el12), [0, el_los_deg] */
    int reflecting_side;          /* side of the last bounce: +1 left, -1 right, 0 for LOS/blocked */
} ut_classification;

/**
 * Classifies one satellite in one trench.
 *
 *  trench             the street; widths > 0, heights >= 0, all finite.
 *  street_azimuth_deg direction of the street axis, clockwise from north, any finite value.
 *  antenna_height_m   antenna above the road, finite. Facade heights are seen from the
 *                     antenna (h - antenna_height_m); a facade at or below it masks nothing.
 *  lateral_offset_m   antenna offset from the centreline, positive to the left, strictly
 *                     between -trench->w_right_m and trench->w_left_m.
 *  sat_azimuth_deg    satellite azimuth from the antenna, clockwise from north, any finite value.
 *  sat_elevation_deg  satellite elevation, [0, 90].
 *  out                the classification; written only on UT_OK.
 *
 * Geometry (see docs: trench-model §1-2): beta = sat_azimuth - street_azimuth;
 * sin(beta) > 0 puts the satellite on the right. A satellite along the street axis
 * (sin(beta) = 0) is LOS. When a one- and a two-reflection path coexist, the shorter
 * one-reflection path is reported. The extra path of a reflection is
 * 2 * (distance from the antenna to the mirror planes) * cos(el) * |sin(beta)|.
 *
 * Returns UT_OK, or: UT_ERR_NULL_ARGUMENT (trench or out NULL), UT_ERR_NOT_FINITE,
 * UT_ERR_WIDTH_NOT_POSITIVE, UT_ERR_HEIGHT_NEGATIVE, UT_ERR_ELEVATION_OUT_OF_RANGE,
 * UT_ERR_ANTENNA_OUTSIDE_TRENCH. Pure: no I/O, no globals, no allocation; thread-safe.
 *
 * Example:
 *     ut_trench t = {10.0, 10.0, 20.0, 20.0};
 *     ut_classification c;
 *     if (ut_classify(&t, 0.0, 1.5, 0.0, 90.0, 30.0, &c) == UT_OK && c.path == UT_PATH_ONE_REFLECTION)
 *         corrected_range_m = pseudorange_m - c.extra_path_m;
 */
ut_status ut_classify(const ut_trench *trench, double street_azimuth_deg, double antenna_height_m,
                      double lateral_offset_m, double sat_azimuth_deg, double sat_elevation_deg,
                      ut_classification *out);

/* ------------------------------------------------------------------------- */
/* Trench map                                                                */
/* ------------------------------------------------------------------------- */

/** An open trench map (a GeoPackage written by utrench-extract). Opaque. */
typedef struct ut_map ut_map;

/**
 * Opens a trench map read-only, checks its layout version and tables, and loads
 * the arcs into memory, so that every later query is served from memory.
 *
 *  path  file path, UTF-8, not NULL.
 *  map   receives the handle (NULL on failure); close it with ut_map_close().
 *
 * Returns UT_OK, or UT_ERR_NULL_ARGUMENT, UT_ERR_MAP_NOT_FOUND, UT_ERR_MAP_NOT_GEOPACKAGE,
 * UT_ERR_MAP_VERSION, UT_ERR_MAP_CORRUPT, UT_ERR_MAP_EMPTY, UT_ERR_OUT_OF_MEMORY.
 *
 * Threads: once open, a map handle is immutable. Any number of threads may call
 * ut_map_match()/ut_map_candidates()/ut_map_info() on it at once; only ut_map_close()
 * must not run concurrently with them.
 */
ut_status ut_map_open(const char *path, ut_map **map);

/** Closes a map; NULL is accepted and ignored. */
void ut_map_close(ut_map *map);

/** Summary of an open map. */
typedef struct ut_map_info {
    int64_t num_arcs;
    int layout_version_major;
    int layout_version_minor;
    double min_lat_deg, min_lon_deg, max_lat_deg, max_lon_deg; /* bounding box of the arcs */
} ut_map_info;

/** Fills *info. Returns UT_OK or UT_ERR_NULL_ARGUMENT. */
ut_status ut_map_info_get(const ut_map *map, ut_map_info *info);

/** One arc matched to a position. */
typedef struct ut_match {
    int64_t arc_id;            /* the arc's id in the map */
    int64_t source_id;         /* the source feature id (e.g. the OSM way id), 0 if unknown */
    ut_trench trench;          /* the arc's trench, left/right relative to the digitised direction */
    double street_azimuth_deg; /* bearing of the arc at the matched point, digitised direction, [0, 360) */
    double along_track_m;      /* distance from the arc's first vertex to the matched point, along it */
    double arc_length_m;       /* the arc's whole length */
    double lateral_offset_m;   /* signed distance from the arc to the query point, positive to the left */
    double distance_m;         /* unsigned horizontal distance from the query point to the arc */
    double matched_lat_deg;    /* the closest point on the arc */
    double matched_lon_deg;
    double heading_difference_deg; /* |heading - street axis| folded to [0, 90]; NaN without a heading */
    double score;              /* lower is better: distance plus the heading penalty (metres) */
    double coverage_left;      /* share of the arc's stations that found a left facade, [0, 1] */
    double coverage_right;
    double w_left_spread_m;    /* robust spread of the width/height along the arc (>= 0) */
    double w_right_spread_m;
    double h_left_spread_m;
    double h_right_spread_m;
} ut_match;

/**
 * Finds the arc under a rough fix.
 *
 *  lat_deg, lon_deg  the fix, [-90, 90] and any finite longitude.
 *  heading_deg       the direction of travel, clockwise from north; NaN when unknown.
 *                    With a heading, arcs whose axis (either direction) is aligned with it
 *                    are preferred: score = distance_m + 20 m * sin(heading difference).
 *                    Without one, score = distance_m.
 *  max_distance_m    search radius, > 0.
 *  match             the best-scoring arc; written only on UT_OK.
 *
 * Returns UT_OK, or UT_ERR_NULL_ARGUMENT, UT_ERR_NOT_FINITE, UT_ERR_LATITUDE_OUT_OF_RANGE,
 * UT_ERR_DISTANCE_NOT_POSITIVE, UT_ERR_MAP_NO_ARC_NEAR. Allocates nothing.
 */
ut_status ut_map_match(const ut_map *map, double lat_deg, double lon_deg, double heading_deg,
                       double max_distance_m, ut_match *match);

/**
 * Like ut_map_match(), but returns up to capacity arcs within max_distance_m, best score
 * first, for callers that weigh candidate arcs themselves. *count receives the number
 * written (0 with UT_ERR_MAP_NO_ARC_NEAR). capacity 0 is allowed (only *count is set).
 * Allocates nothing.
 */
ut_status ut_map_candidates(const ut_map *map, double lat_deg, double lon_deg, double heading_deg,
                            double max_distance_m, ut_match *matches, size_t capacity, size_t *count);

#ifdef __cplusplus
}
#endif

#endif /* URBANTRENCH_UT_H */
