// Atmospheric corrections for single-frequency positioning. Angles in radians.
#pragma once

#include "ut/gnss/rinex_nav.hpp"
#include "ut/gnss/types.hpp"

namespace ut::gnss {

// Klobuchar ionospheric delay on GPS L1 (1575.42 MHz) in metres, IS-GPS-200
// 20.3.3.5.2.5; t is GPST (the local time uses its seconds of day). Scale to another
// frequency f by (1575.42e6 / f)^2. Returns 0 for elevations <= 0, and NaN when params
// are not valid (no coefficients in the navigation header), so callers flag the range.
double klobuchar_delay_m(const KlobucharParams &params, const GpsTime &t, double lat_rad, double lon_rad,
                         double azimuth_rad, double elevation_rad);

// Saastamoinen tropospheric delay (hydrostatic + wet) in metres with a standard
// atmosphere at the receiver height: p = 1013.25 (1 - 2.2557e-5 h)^5.2568 hPa,
// T = 15 - 6.5e-3 h + 273.16 K, relative humidity 0.7 (as RTKLIB). Heights below -100 m
// or above 1e4 m and elevations <= 0 give 0.
double saastamoinen_delay_m(double lat_rad, double height_m, double elevation_rad,
                            double relative_humidity = 0.7);

}  // namespace ut::gnss
