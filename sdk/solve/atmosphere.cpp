#include "solve/atmosphere.hpp"

#include <cmath>

#include "core/angles.hpp"
#include "core/geodesy.hpp"

namespace ut::solve {

double saastamoinen_delay_m(double lat_rad, double height_m, double el_rad) {
    if (el_rad <= 0.0 || height_m < -100.0 || height_m > 1e4) return 0.0;
    const double h_m = height_m < 0.0 ? 0.0 : height_m;
    const double pressure_hpa = 1013.25 * std::pow(1.0 - 2.2557e-5 * h_m, 5.2568);
    const double temperature_k = 15.0 - 6.5e-3 * h_m + 273.16;
    const double humidity = 0.7;
    const double vapour_hpa =
        6.108 * humidity * std::exp((17.15 * temperature_k - 4684.0) / (temperature_k - 38.45));
    const double cos_zenith = std::sin(el_rad);
    const double hydrostatic_m = 0.0022768 * pressure_hpa /
                                 (1.0 - 0.00266 * std::cos(2.0 * lat_rad) - 0.00028 * h_m / 1e3) / cos_zenith;
    const double wet_m = 0.002277 * (1255.0 / temperature_k + 0.05) * vapour_hpa / cos_zenith;
    return hydrostatic_m + wet_m;
}

double iono_obliquity(double el_rad) {
    const double el_sc = el_rad / kPi;
    const double t = 0.53 - el_sc;
    return 1.0 + 16.0 * t * t * t;
}

double klobuchar_delay_m(const double alpha[4], const double beta[4], double lat_rad, double lon_rad,
                         double az_rad, double el_rad, double tow_s) {
    if (el_rad <= 0.0) return 0.0;
    // The model works in semicircles.
    const double el_sc = el_rad / kPi;
    const double psi = 0.0137 / (el_sc + 0.11) - 0.022;  // Earth-centred angle to the pierce point
    double phi_i = lat_rad / kPi + psi * std::cos(az_rad);
    if (phi_i > 0.416) phi_i = 0.416;
    if (phi_i < -0.416) phi_i = -0.416;
    const double lambda_i = lon_rad / kPi + psi * std::sin(az_rad) / std::cos(phi_i * kPi);
    const double phi_m = phi_i + 0.064 * std::cos((lambda_i - 1.617) * kPi);
    double local_time_s = 43200.0 * lambda_i + tow_s;
    local_time_s -= std::floor(local_time_s / 86400.0) * 86400.0;
    const double obliquity = iono_obliquity(el_rad);
    double amplitude_s = alpha[0] + phi_m * (alpha[1] + phi_m * (alpha[2] + phi_m * alpha[3]));
    double period_s = beta[0] + phi_m * (beta[1] + phi_m * (beta[2] + phi_m * beta[3]));
    if (amplitude_s < 0.0) amplitude_s = 0.0;
    if (period_s < 72000.0) period_s = 72000.0;
    const double phase = 2.0 * kPi * (local_time_s - 50400.0) / period_s;
    double delay_s = 5e-9;
    if (std::fabs(phase) < 1.57) {
        const double p2 = phase * phase;
        delay_s += amplitude_s * (1.0 - p2 / 2.0 + p2 * p2 / 24.0);
    }
    return kSpeedOfLight_m_s * obliquity * delay_s;
}

}  // namespace ut::solve
