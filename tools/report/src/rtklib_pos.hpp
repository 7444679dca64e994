// RTKLIB solution files (rnx2rtkp / rtkpost .pos) read into epochs, and their rows in
// the replay's epochs.csv format (mode "rtklib", no protection levels), with errors
// against a reference trajectory, so utrench-report can put RTKLIB next to the modes.
#pragma once

#include <Eigen/Core>
#include <istream>
#include <optional>
#include <string>
#include <vector>

#include "ut/gnss/truth.hpp"
#include "ut/gnss/types.hpp"

namespace ut_report {

struct PosEpoch {
    ut::gnss::GpsTime time;  // converted to GPST
    Eigen::Vector3d ecef_m = Eigen::Vector3d::Zero();
    int quality = 0;  // RTKLIB Q: 1 fix, 2 float, 3 sbas, 4 dgps, 5 single, 6 ppp
    int num_sats = 0;
};

struct PosFile {
    enum class Coordinates { kUnknown, kEcef, kLlhDeg, kLlhDms };
    enum class TimeSystem { kGpst, kUtc, kJst };
    Coordinates coordinates = Coordinates::kUnknown;
    TimeSystem time_system = TimeSystem::kGpst;
    // "% obs start : ... (week1900 126641.7s)": the first observation epoch, which is
    // also t = 0 of the smartLoc point3 truth when RTKLIB ran on the whole file.
    std::optional<ut::gnss::GpsTime> obs_start;
    std::vector<PosEpoch> epochs;  // file order
};

// Header comment lines ('%') decide the layout: the column header names the time system
// (GPST/UTC/JST) and the coordinates (x-ecef / latitude(deg) / latitude(d'")); the
// time form (calendar "Y/M/D h:m:s" or "week tow") is read per line. Without a column
// header the layout is guessed from the first data line (ECEF if |x| > 1000 km).
// Throws std::runtime_error for a file that is not an RTKLIB position file (ENU
// baseline or NMEA output, no solution columns); bad lines are counted in diag.
PosFile parse_pos(std::istream &in, ut::gnss::Diagnostics *diag);
PosFile read_pos(const std::string &path, ut::gnss::Diagnostics *diag);

struct PosConversion {
    std::string csv;  // epochs.csv text, header included
    long long rows = 0;
    long long with_truth = 0;
};

// One epochs.csv row per solution (status ok, mode `mode`); err_* against the truth
// interpolated at the solution time, in ENU at the truth point; empty when the truth
// does not cover that time (or truth is null).
PosConversion pos_to_epochs_csv(const PosFile &pos, const ut::gnss::Truth *truth, const std::string &mode);

}  // namespace ut_report
