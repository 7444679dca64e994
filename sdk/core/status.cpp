#include "urbantrench/ut.h"

#define UT_STR2(x) #x
#define UT_STR(x) UT_STR2(x)

extern "C" const char *ut_version(void) {
    return UT_STR(UT_VERSION_MAJOR) "." UT_STR(UT_VERSION_MINOR) "." UT_STR(UT_VERSION_PATCH);
}

extern "C" int32_t ut_version_number(void) {
    return UT_VERSION_NUMBER;
}

extern "C" const char *ut_status_str(ut_status status) {
    switch (status) {
        case UT_OK:
            return "ok";
        case UT_ERR_NULL_ARGUMENT:
            return "a required pointer is NULL";
        case UT_ERR_NOT_FINITE:
            return "a number is NaN or infinite";
        case UT_ERR_WIDTH_NOT_POSITIVE:
            return "a trench width is not positive";
        case UT_ERR_HEIGHT_NEGATIVE:
            return "a facade height is negative";
        case UT_ERR_ELEVATION_OUT_OF_RANGE:
            return "a satellite elevation is outside [0, 90] degrees";
        case UT_ERR_ANTENNA_OUTSIDE_TRENCH:
            return "the antenna is not between the facades";
        case UT_ERR_INVALID_CONFIG:
            return "a configuration value is out of range";
        case UT_ERR_LATITUDE_OUT_OF_RANGE:
            return "a latitude is outside [-90, 90] degrees";
        case UT_ERR_DISTANCE_NOT_POSITIVE:
            return "a search distance is not positive";
        case UT_ERR_UNKNOWN_CONSTELLATION:
            return "unknown constellation";
        case UT_ERR_INVALID_MODE:
            return "unknown solver mode";
        case UT_ERR_STRUCT_VERSION:
            return "a struct's struct_size or reserved fields are not of a version this library reads";
        case UT_ERR_REGION_INVALID:
            return "invalid region box (longitude outside [-180, 180], or min >= max)";
        case UT_ERR_MEMORY_TOO_SMALL:
            return "the caller-provided memory is smaller than its size query asks for";
        case UT_ERR_OPENING_INVALID:
            return "invalid opening (end_m <= start_m, a side other than +1 / -1, or too many)";
        case UT_ERR_MAP_NOT_FOUND:
            return "map file not found or not readable";
        case UT_ERR_MAP_NOT_GEOPACKAGE:
            return "the file is not a GeoPackage";
        case UT_ERR_MAP_VERSION:
            return "unsupported map layout major version";
        case UT_ERR_MAP_CORRUPT:
            return "the map is corrupt (missing table, column or malformed geometry)";
        case UT_ERR_MAP_EMPTY:
            return "the map holds no arcs";
        case UT_ERR_MAP_NO_ARC_NEAR:
            return "no arc within the search distance";
        case UT_ERR_MAP_OUTSIDE_REGION:
            return "the search reaches beyond the region the map holds (recentre it)";
        case UT_ERR_MAP_NOT_BLOB:
            return "the bytes are not a UTB map blob (wrong magic)";
        case UT_ERR_MAP_TRUNCATED:
            return "the map blob is truncated (shorter than its header or the size its header gives)";
        case UT_ERR_MAP_CHECKSUM:
            return "the map blob's CRC-32 does not match its bytes";
        case UT_ERR_TOO_FEW_SATELLITES:
            return "too few usable satellites";
        case UT_ERR_TOO_MANY_SATELLITES:
            return "more satellites than UT_MAX_SATELLITES";
        case UT_ERR_DUPLICATE_SATELLITE:
            return "the same satellite appears twice in the epoch";
        case UT_ERR_POSITION_NOT_NEAR_EARTH:
            return "position not near the Earth's surface";
        case UT_ERR_SATELLITE_NOT_IN_ORBIT:
            return "a satellite position is not in orbit";
        case UT_ERR_ALL_BELOW_HORIZON:
            return "every satellite is below the elevation mask";
        case UT_ERR_MAP_MISMATCH:
            return "no map arc matches the rough fix";
        case UT_ERR_SINGULAR_GEOMETRY:
            return "singular satellite geometry";
        case UT_ERR_NOT_CONVERGED:
            return "the solution did not converge";
        case UT_ERR_NO_MAP:
            return "this mode needs a map or a trench";
        case UT_ERR_SIGMA_NOT_POSITIVE:
            return "a satellite sigma is not positive";
        case UT_ERR_TIME_OUT_OF_RANGE:
            return "GPS week or time of week out of range";
        case UT_ERR_INTEGRITY_FAILED:
            return "the residual test still fails after the allowed exclusions: do not use this solution";
        case UT_ERR_INTEGRITY_UNAVAILABLE:
            return "solved, but no protection level bounds it (no redundancy, or too much unmonitored fault risk)";
        case UT_ERR_COVARIANCE_NOT_FINITE:
            return "the covariance or a protection level is not finite and positive";
        case UT_ERR_SIGMA_OUT_OF_RANGE:
            return "a satellite sigma is outside [1e-3, 1e5] m";
        case UT_ERR_NO_SOLUTION_YET:
            return "no epoch solved yet since the solver was created or its evidence reset";
        case UT_ERR_OUT_OF_MEMORY:
            return "out of memory";
        case UT_ERR_INTERNAL:
            return "internal error";
    }
    return "unknown status";
}
