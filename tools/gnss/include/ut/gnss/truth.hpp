// Reference trajectories: the smartLoc "point3 t x y z ..." text (t seconds since a
// start time given by the caller, ECEF metres), the simulator's truth.csv
// (gps_week,tow_s,lat_deg,lon_deg,height_m[,lateral_offset_m,arc_id,heading_deg,speed_m_s])
// and an ECEF CSV (gps_week,tow_s,x_m,y_m,z_m). The format is detected from the content.
#pragma once

#include <Eigen/Core>
#include <istream>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "ut/gnss/types.hpp"

namespace ut::gnss {

struct TruthSample {
    GpsTime time;
    Eigen::Vector3d ecef_m = Eigen::Vector3d::Zero();
    double lateral_offset_m = std::numeric_limits<double>::quiet_NaN();  // simulator truth only
    long long arc_id = -1;                                               // -1 unknown
    double heading_deg = std::numeric_limits<double>::quiet_NaN();
    double speed_m_s = std::numeric_limits<double>::quiet_NaN();
};

enum class TruthFormat { Point3, GeodeticCsv, EcefCsv, Unknown };

struct Truth {
    TruthFormat format = TruthFormat::Unknown;
    std::vector<TruthSample> samples;  // sorted by time

    // Linear interpolation in ECEF between the two samples around t; nullopt when t is
    // outside the trajectory or the bracketing samples are more than max_gap_s apart.
    // A sample within 1 ms of t is returned as is.
    std::optional<Eigen::Vector3d> position_at(const GpsTime &t, double max_gap_s = 1.5) const;
    // The sample at t itself (within 1 ms), if any (to read arc_id/lateral offset).
    const TruthSample *sample_at(const GpsTime &t) const;
};

struct TruthReadOptions {
    // Time of t = 0 for the point3 format (smartLoc Berlin: week 1900, tow 126641.7).
    // When absent, point3 files are refused with a warning and an empty result.
    std::optional<GpsTime> point3_start;
};

// Throws std::runtime_error only when the file cannot be opened; bad lines are skipped
// with counted warnings.
Truth read_truth(const std::string &path, const TruthReadOptions &options = {}, Diagnostics *diag = nullptr);
Truth parse_truth(std::istream &in, const TruthReadOptions &options = {}, Diagnostics *diag = nullptr);

}  // namespace ut::gnss
