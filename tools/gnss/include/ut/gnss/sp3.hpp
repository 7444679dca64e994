// SP3-c/d precise orbits (positions km, clocks microseconds) for checking the
// broadcast orbit code; GPST only (the time system of the file is checked).
#pragma once

#include <Eigen/Core>
#include <istream>
#include <map>
#include <string>
#include <vector>

#include "ut/gnss/types.hpp"

namespace ut::gnss {

struct Sp3Record {
    GpsTime time;
    Eigen::Vector3d pos_ecef_m = Eigen::Vector3d::Zero();
    double clock_s = 0.0;
    bool has_clock = false;  // false for the 999999.999999 "no value"
};

struct Sp3File {
    std::string time_system = "GPS";
    std::map<SatId, std::vector<Sp3Record>> records;  // per satellite, by time
};

Sp3File read_sp3(const std::string &path, Diagnostics *diag = nullptr);
Sp3File parse_sp3(std::istream &in, Diagnostics *diag = nullptr);

}  // namespace ut::gnss
