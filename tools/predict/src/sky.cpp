#include "sky.hpp"

#include <cmath>

namespace ut::predict {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kRadPerDeg = kPi / 180.0;
constexpr double kWgs84A_m = 6378137.0;
constexpr double kWgs84F = 1.0 / 298.257223563;
constexpr double kEarthRotation_rad_s = 7.2921151467e-5;
constexpr double kGm_m3_s2 = 3.986005e14;
}  // namespace

bool to_constellation(ut::gnss::System system, ut_constellation *out) {
    switch (system) {
        case ut::gnss::System::Gps:
            *out = UT_CONSTELLATION_GPS;
            return true;
        case ut::gnss::System::Glonass:
            *out = UT_CONSTELLATION_GLONASS;
            return true;
        case ut::gnss::System::Galileo:
            *out = UT_CONSTELLATION_GALILEO;
            return true;
        case ut::gnss::System::Beidou:
            *out = UT_CONSTELLATION_BEIDOU;
            return true;
        case ut::gnss::System::Qzss:
            *out = UT_CONSTELLATION_QZSS;
            return true;
        default:
            return false;
    }
}

std::vector<SkyEpoch> sky_from_nav(const ut::gnss::EphemerisStore &store, const std::vector<ut::gnss::System> &systems,
                                   const ut::gnss::GpsTime &start, double duration_s, double step_s, long *missing) {
    std::vector<SkyEpoch> out;
    std::vector<ut::gnss::SatId> sats;
    for (const auto &s : store.satellites())
        for (const auto sys : systems)
            if (s.system == sys) sats.push_back(s);
    long miss = 0;
    for (double t = 0.0; t < duration_s - 1e-9; t += step_s) {
        SkyEpoch e;
        e.time = start.plus_seconds(t).normalised();
        for (const auto &s : sats) {
            ut_constellation c;
            if (!to_constellation(s.system, &c)) continue;
            ut::gnss::SatState st;
            if (store.satellite_state(s, e.time, &st) != ut::gnss::EphemerisStatus::Ok) {
                ++miss;
                continue;
            }
            e.sat_ecef_m.push_back(st.pos_ecef_m);
            e.constellation.push_back(c);
            e.sat.push_back(s);
        }
        out.push_back(std::move(e));
    }
    if (missing) *missing = miss;
    return out;
}

std::vector<SkyEpoch> sky_walker(const ut::gnss::GpsTime &start, double duration_s, double step_s) {
    constexpr int kPlanes = 6, kPerPlane = 4, kPhasing = 2;
    constexpr double kRadius_m = 26560e3, kInclination_rad = 55.0 * kRadPerDeg;
    const double mean_motion_rad_s = std::sqrt(kGm_m3_s2 / (kRadius_m * kRadius_m * kRadius_m));
    std::vector<SkyEpoch> out;
    for (double t = 0.0; t < duration_s - 1e-9; t += step_s) {
        SkyEpoch e;
        e.time = start.plus_seconds(t).normalised();
        const double t_s = e.time.seconds();
        for (int p = 0; p < kPlanes; ++p)
            for (int k = 0; k < kPerPlane; ++k) {
                const double raan = 2.0 * kPi * p / kPlanes;
                const double u = 2.0 * kPi * k / kPerPlane + 2.0 * kPi * kPhasing * p / (kPlanes * kPerPlane) +
                                 std::fmod(mean_motion_rad_s * t_s, 2.0 * kPi);
                const double node = raan - std::fmod(kEarthRotation_rad_s * t_s, 2.0 * kPi);
                const double xo = kRadius_m * std::cos(u), yo = kRadius_m * std::sin(u);
                const Eigen::Vector3d pos(xo * std::cos(node) - yo * std::cos(kInclination_rad) * std::sin(node),
                                          xo * std::sin(node) + yo * std::cos(kInclination_rad) * std::cos(node),
                                          yo * std::sin(kInclination_rad));
                e.sat_ecef_m.push_back(pos);
                e.constellation.push_back(UT_CONSTELLATION_GPS);
                e.sat.push_back(ut::gnss::SatId{ut::gnss::System::Gps, p * kPerPlane + k + 1});
            }
        out.push_back(std::move(e));
    }
    return out;
}

Eigen::Vector3d geodetic_to_ecef(double lat_deg, double lon_deg, double height_m) {
    const double lat = lat_deg * kRadPerDeg, lon = lon_deg * kRadPerDeg;
    const double e2 = kWgs84F * (2.0 - kWgs84F);
    const double n = kWgs84A_m / std::sqrt(1.0 - e2 * std::sin(lat) * std::sin(lat));
    return {(n + height_m) * std::cos(lat) * std::cos(lon), (n + height_m) * std::cos(lat) * std::sin(lon),
            (n * (1.0 - e2) + height_m) * std::sin(lat)};
}

LocalFrame::LocalFrame(double lat_deg, double lon_deg, double height_m)
    : origin_ecef_m(geodetic_to_ecef(lat_deg, lon_deg, height_m)) {
    const double lat = lat_deg * kRadPerDeg, lon = lon_deg * kRadPerDeg;
    const double sl = std::sin(lat), cl = std::cos(lat), so = std::sin(lon), co = std::cos(lon);
    ecef_to_enu << -so, co, 0.0, -sl * co, -sl * so, cl, cl * co, cl * so, sl;
}

void LocalFrame::sky(const SkyEpoch &epoch, double mask_deg, std::vector<SkySat> *out) const {
    out->clear();
    const double sin_mask = std::sin(mask_deg * kRadPerDeg);
    for (std::size_t i = 0; i < epoch.sat_ecef_m.size(); ++i) {
        const Eigen::Vector3d enu = ecef_to_enu * (epoch.sat_ecef_m[i] - origin_ecef_m);
        const double r = enu.norm();
        if (!(r > 0.0) || enu.z() < sin_mask * r || enu.z() <= 0.0) continue;
        SkySat s;
        s.constellation = epoch.constellation[i];
        s.el_deg = std::asin(enu.z() / r) / kRadPerDeg;
        double az = std::atan2(enu.x(), enu.y()) / kRadPerDeg;
        s.az_deg = az < 0.0 ? az + 360.0 : az;
        out->push_back(s);
    }
}

}  // namespace ut::predict
