// Angle units inside the SDK: radians carried in a type, degrees only at the API.
#pragma once

#include <cmath>

namespace ut {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDegPerRad = 180.0 / kPi;
inline constexpr double kRadPerDeg = kPi / 180.0;

struct Radians {
    double value;
};
struct Degrees {
    double value;
};

inline constexpr Radians to_radians(Degrees d) {
    return Radians{d.value * kRadPerDeg};
}
inline constexpr Degrees to_degrees(Radians r) {
    return Degrees{r.value * kDegPerRad};
}

// Sine and cosine of an angle in degrees, exact at multiples of 90 degrees (so a
// satellite exactly along a street gets sin(beta) == 0, not 1e-16).
inline void sincos_deg(double angle_deg, double *sin_out, double *cos_out) {
    double r = std::fmod(angle_deg, 360.0);
    if (r < 0) r += 360.0;
    const double quarter = std::round(r / 90.0);
    const double rem_rad = (r - 90.0 * quarter) * kRadPerDeg;  // in [-45, 45] deg
    const double s = std::sin(rem_rad);
    const double c = std::cos(rem_rad);
    switch (static_cast<int>(quarter) & 3) {
        case 0:
            *sin_out = s;
            *cos_out = c;
            break;
        case 1:
            *sin_out = c;
            *cos_out = -s;
            break;
        case 2:
            *sin_out = -s;
            *cos_out = -c;
            break;
        default:
            *sin_out = -c;
            *cos_out = s;
            break;
    }
    // Avoid -0.0 so callers comparing signs see a clean zero.
    if (*sin_out == 0.0) *sin_out = 0.0;
    if (*cos_out == 0.0) *cos_out = 0.0;
}

// Wraps an angle in degrees to [0, 360).
inline double wrap_360_deg(double angle_deg) {
    double r = std::fmod(angle_deg, 360.0);
    if (r < 0) r += 360.0;
    if (r >= 360.0) r -= 360.0;
    return r;
}

}  // namespace ut
