#include "ut/gnss/corrections.hpp"

#include <cmath>
#include <limits>

#include "core/angles.hpp"
#include "core/geodesy.hpp"

namespace ut::gnss {

double klobuchar_delay_m(const KlobucharParams &params, const GpsTime &t, double lat_rad, double lon_rad,
                         double azimuth_rad, double elevation_rad) {
    if (!params.valid) return std::numeric_limits<double>::quiet_NaN();
    if (!(elevation_rad > 0.0)) return 0.0;
    // The ICD works in semicircles.
    const double el = elevation_rad / kPi;
    const double psi = 0.0137 / (el + 0.11) - 0.022;
    double phi_i = lat_rad / kPi + psi * std::cos(azimuth_rad);
    if (phi_i > 0.416) phi_i = 0.416;
    if (phi_i < -0.416) phi_i = -0.416;
    const double lambda_i = lon_rad / kPi + psi * std::sin(azimuth_rad) / std::cos(phi_i * kPi);
    const double phi_m = phi_i + 0.064 * std::cos((lambda_i - 1.617) * kPi);
    double local_s = 4.32e4 * lambda_i + t.tow_s;
    local_s = std::fmod(local_s, kSecondsPerDay);
    if (local_s < 0) local_s += kSecondsPerDay;
    const double f = 1.0 + 16.0 * std::pow(0.53 - el, 3.0);
    double amp = 0.0, per = 0.0, pm = 1.0;
    for (int n = 0; n < 4; ++n) {
        amp += params.alpha[n] * pm;
        per += params.beta[n] * pm;
        pm *= phi_m;
    }
    if (amp < 0.0) amp = 0.0;
    if (per < 72000.0) per = 72000.0;
    const double x = 2.0 * kPi * (local_s - 50400.0) / per;
    const double delay_s =
        std::fabs(x) < 1.57 ? f * (5e-9 + amp * (1.0 - x * x / 2.0 + x * x * x * x / 24.0)) : f * 5e-9;
    return kSpeedOfLight_m_s * delay_s;
}

double saastamoinen_delay_m(double lat_rad, double height_m, double elevation_rad, double relative_humidity) {
    if (!(height_m >= -100.0 && height_m <= 1.0e4) || !(elevation_rad > 0.0)) return 0.0;
    const double h = height_m < 0.0 ? 0.0 : height_m;
    const double pressure_hpa = 1013.25 * std::pow(1.0 - 2.2557e-5 * h, 5.2568);
    const double temp_k = 15.0 - 6.5e-3 * h + 273.16;
    const double e_hpa = 6.108 * relative_humidity * std::exp((17.15 * temp_k - 4684.0) / (temp_k - 38.45));
    const double cos_z = std::cos(kPi / 2.0 - elevation_rad);
    const double dry =
        0.0022768 * pressure_hpa / (1.0 - 0.00266 * std::cos(2.0 * lat_rad) - 0.00028 * h / 1e3) / cos_z;
    const double wet = 0.002277 * (1255.0 / temp_k + 0.05) * e_hpa / cos_z;
    return dry + wet;
}

}  // namespace ut::gnss
