// Shared helpers of the replay tests: temp folders, running programs, reading CSV.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>
#include "common/data_dir.hpp"
#include "common/temp_dir.hpp"

namespace ut_test {

using ut_test::make_temp_dir;

// Runs a shell command; returns its exit status (-1 if it did not exit normally).
inline int run_command(const std::string &cmd) {
    const int rc = std::system(cmd.c_str());
    if (rc == -1 || !WIFEXITED(rc)) return -1;
    return WEXITSTATUS(rc);
}

inline std::string read_text(const std::string &path) {
    std::ifstream in(path);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

inline bool file_exists(const std::string &p) {
    return std::ifstream(p).good();
}

inline std::vector<std::string> split_csv(const std::string &line) {
    std::vector<std::string> out;
    std::string cur;
    for (char c : line) {
        if (c == ',') {
            out.push_back(cur);
            cur.clear();
        } else if (c != '\r') {
            cur += c;
        }
    }
    out.push_back(cur);
    return out;
}

// A CSV file as rows of name -> text.
inline std::vector<std::map<std::string, std::string>> read_csv(const std::string &path) {
    std::ifstream in(path);
    std::string line;
    std::vector<std::map<std::string, std::string>> rows;
    if (!std::getline(in, line)) return rows;
    const auto names = split_csv(line);
    while (std::getline(in, line)) {
        const auto f = split_csv(line);
        std::map<std::string, std::string> r;
        for (std::size_t i = 0; i < names.size() && i < f.size(); ++i) r[names[i]] = f[i];
        rows.push_back(std::move(r));
    }
    return rows;
}

inline std::string berlin_dir() {
    return ut_test::data_dir() + "/gnss/berlin-potsdamer-2016/";
}

// WGS84 geodetic -> ECEF, written here again so the tests do not trust the SDK's.
inline void geodetic_to_ecef_test(double lat_deg, double lon_deg, double h, double out[3]) {
    const double a = 6378137.0, f = 1.0 / 298.257223563, e2 = f * (2 - f);
    const double lat = lat_deg * M_PI / 180.0, lon = lon_deg * M_PI / 180.0;
    const double n = a / std::sqrt(1 - e2 * std::sin(lat) * std::sin(lat));
    out[0] = (n + h) * std::cos(lat) * std::cos(lon);
    out[1] = (n + h) * std::cos(lat) * std::sin(lon);
    out[2] = (n * (1 - e2) + h) * std::sin(lat);
}

}  // namespace ut_test
