#include "core/geodesy.hpp"

#include <cmath>

#include <Eigen/Dense>

#include "core/angles.hpp"

namespace ut {

Eigen::Vector3d geodetic_to_ecef(const Geodetic &g) {
    const double sin_lat = std::sin(g.lat_rad), cos_lat = std::cos(g.lat_rad);
    const double n_m = kWgs84A_m / std::sqrt(1.0 - kWgs84E2 * sin_lat * sin_lat);
    return {(n_m + g.height_m) * cos_lat * std::cos(g.lon_rad),
            (n_m + g.height_m) * cos_lat * std::sin(g.lon_rad),
            (n_m * (1.0 - kWgs84E2) + g.height_m) * sin_lat};
}

Geodetic ecef_to_geodetic(const Eigen::Vector3d &ecef_m) {
    const double x = ecef_m.x(), y = ecef_m.y(), z = ecef_m.z();
    const double p_m = std::hypot(x, y);
    const double lon_rad = std::atan2(y, x);
    if (p_m < 1e-9) {  // on the polar axis
        const double b_m = kWgs84A_m * (1.0 - kWgs84F);
        return {z >= 0 ? kPi / 2 : -kPi / 2, 0.0, std::fabs(z) - b_m};
    }
    double lat_rad = std::atan2(z, p_m * (1.0 - kWgs84E2));
    double height_m = 0.0;
    for (int i = 0; i < 6; ++i) {
        const double sin_lat = std::sin(lat_rad);
        const double n_m = kWgs84A_m / std::sqrt(1.0 - kWgs84E2 * sin_lat * sin_lat);
        height_m = p_m / std::cos(lat_rad) - n_m;
        const double next = std::atan2(z, p_m * (1.0 - kWgs84E2 * n_m / (n_m + height_m)));
        if (std::fabs(next - lat_rad) < 1e-13) {
            lat_rad = next;
            break;
        }
        lat_rad = next;
    }
    // Height from the converged latitude, robust near the poles too.
    const double sin_lat = std::sin(lat_rad), cos_lat = std::cos(lat_rad);
    const double n_m = kWgs84A_m / std::sqrt(1.0 - kWgs84E2 * sin_lat * sin_lat);
    height_m = p_m * cos_lat + z * sin_lat - kWgs84A_m * kWgs84A_m / n_m;
    return {lat_rad, lon_rad, height_m};
}

Eigen::Matrix3d ecef_to_enu_rotation(double lat_rad, double lon_rad) {
    const double sl = std::sin(lat_rad), cl = std::cos(lat_rad);
    const double so = std::sin(lon_rad), co = std::cos(lon_rad);
    Eigen::Matrix3d r;
    r << -so, co, 0.0, -sl * co, -sl * so, cl, cl * co, cl * so, sl;
    return r;
}

AzEl azimuth_elevation(const Eigen::Vector3d &receiver_ecef_m, const Geodetic &receiver,
                       const Eigen::Vector3d &satellite_ecef_m) {
    const Eigen::Vector3d enu =
        ecef_to_enu_rotation(receiver.lat_rad, receiver.lon_rad) * (satellite_ecef_m - receiver_ecef_m);
    const double horizontal_m = std::hypot(enu.x(), enu.y());
    double az = std::atan2(enu.x(), enu.y());
    if (az < 0) az += 2.0 * kPi;
    return {az, std::atan2(enu.z(), horizontal_m)};
}

}  // namespace ut
