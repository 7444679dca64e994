// WGS84 geodesy the SDK needs without a projection library: geodetic <-> ECEF,
// the local East-North-Up frame, and azimuth/elevation of a satellite.
#pragma once

#include <Eigen/Core>

namespace ut {

inline constexpr double kWgs84A_m = 6378137.0;
inline constexpr double kWgs84F = 1.0 / 298.257223563;
inline constexpr double kWgs84E2 = kWgs84F * (2.0 - kWgs84F);
inline constexpr double kEarthRotation_rad_s = 7.2921151467e-5;  // IS-GPS-200 Omega_e_dot
inline constexpr double kSpeedOfLight_m_s = 299792458.0;

struct Geodetic {
    double lat_rad;
    double lon_rad;
    double height_m;  // above the WGS84 ellipsoid
};

Eigen::Vector3d geodetic_to_ecef(const Geodetic &g);

// Iterative (Bowring start, converges to < 1e-9 m in 3 iterations for |h| < 1e6 m).
Geodetic ecef_to_geodetic(const Eigen::Vector3d &ecef_m);

// Rows: east, north, up unit vectors at (lat, lon) in ECEF; enu = R * (ecef - origin).
Eigen::Matrix3d ecef_to_enu_rotation(double lat_rad, double lon_rad);

struct AzEl {
    double azimuth_rad;    // clockwise from north, [0, 2 pi)
    double elevation_rad;  // [-pi/2, pi/2]
};

// Direction from receiver to satellite seen in the receiver's local frame.
AzEl azimuth_elevation(const Eigen::Vector3d &receiver_ecef_m, const Geodetic &receiver,
                       const Eigen::Vector3d &satellite_ecef_m);

}  // namespace ut
