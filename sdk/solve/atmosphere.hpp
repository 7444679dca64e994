// Atmospheric delays for pseudoranges that arrive uncorrected: Saastamoinen troposphere
// with a standard atmosphere, and the GPS broadcast (Klobuchar) ionosphere.
#pragma once

namespace ut::solve {

// Zenith-mapped tropospheric delay (m) at ellipsoidal height height_m for a satellite at
// elevation el_rad. Standard atmosphere (1013.25 hPa, 15 C at sea level, 70 % humidity),
// Saastamoinen's model with 1/sin(el) mapping. 0 below the horizon or outside
// [-100 m, 10 km] where the standard atmosphere is meaningless.
double saastamoinen_delay_m(double lat_rad, double height_m, double el_rad);

// GPS L1 ionospheric delay (m) from the broadcast Klobuchar coefficients (IS-GPS-200
// 20.3.3.5.2.5). alpha/beta as broadcast (s, s/semicircle^k); tow_s = GPS time of week.
double klobuchar_delay_m(const double alpha[4], const double beta[4], double lat_rad, double lon_rad,
                         double az_rad, double el_rad, double tow_s);

// Klobuchar's obliquity factor, used to scale a zenith ionosphere sigma.
double iono_obliquity(double el_rad);

}  // namespace ut::solve
