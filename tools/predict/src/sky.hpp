// The skies of a time window: satellite positions per epoch from broadcast navigation
// files (tools/gnss) or from a generated Walker constellation, and the azimuth and
// elevation of each from a point on the ground.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "predict.hpp"
#include "ut/gnss/ephemeris.hpp"
#include "ut/gnss/types.hpp"

namespace ut::predict {

struct SkyEpoch {
    ut::gnss::GpsTime time;
    std::vector<Eigen::Vector3d> sat_ecef_m;
    std::vector<ut_constellation> constellation;
    std::vector<ut::gnss::SatId> sat;
};

// The SDK's constellation of a system; false for systems the SDK does not take (SBAS, IRNSS).
bool to_constellation(ut::gnss::System system, ut_constellation *out);

// Epochs start, start + step, ... while < start + duration. Satellites of the given systems
// with a usable record at that time; *missing counts satellite-epochs without one.
std::vector<SkyEpoch> sky_from_nav(const ut::gnss::EphemerisStore &store, const std::vector<ut::gnss::System> &systems,
                                   const ut::gnss::GpsTime &start, double duration_s, double step_s, long *missing);

// A GPS-like Walker 24/6/2 constellation (55 deg, 26 560 km circular orbits), its first plane's
// node on the Greenwich meridian at GPS week 0.
std::vector<SkyEpoch> sky_walker(const ut::gnss::GpsTime &start, double duration_s, double step_s);

// WGS84 geodetic (degrees, ellipsoidal metres) to ECEF.
Eigen::Vector3d geodetic_to_ecef(double lat_deg, double lon_deg, double height_m);

// A local East-North-Up frame at a point, to turn ECEF satellite positions into az/el.
struct LocalFrame {
    Eigen::Vector3d origin_ecef_m;
    Eigen::Matrix3d ecef_to_enu;
    LocalFrame(double lat_deg, double lon_deg, double height_m);
    // Satellites of the epoch at or above mask_deg, appended to *out (cleared first).
    void sky(const SkyEpoch &epoch, double mask_deg, std::vector<SkySat> *out) const;
};

}  // namespace ut::predict
