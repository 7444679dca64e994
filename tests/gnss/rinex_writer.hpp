// Test helpers that write RINEX text column-exactly, so that test files are built
// from numbers written in the test instead of copied from real data.
#pragma once

#include <cstdio>
#include <optional>
#include <string>
#include <vector>

namespace ut_test {

inline std::string header_line(const std::string &content, const std::string &label) {
    std::string s = content;
    s.resize(60, ' ');
    return s + label + "\n";
}

inline std::string fmt(const char *f, double v) {
    char b[64];
    std::snprintf(b, sizeof b, f, v);
    return b;
}

// RINEX 2.11 observation header with the given types (max 9 here).
inline std::string v2_obs_header(const std::vector<std::string> &types, char sys = 'M') {
    std::string h =
        header_line(std::string("     2.11           OBSERVATION DATA    ") + sys, "RINEX VERSION / TYPE");
    char b[16];
    std::snprintf(b, sizeof b, "%6zu", types.size());
    std::string t = b;
    for (const auto &ty : types) t += "    " + ty;
    h += header_line(t, "# / TYPES OF OBSERV");
    h += header_line("  2016     6     6    11    10   41.7000000     GPS", "TIME OF FIRST OBS");
    h += header_line("", "END OF HEADER");
    return h;
}

inline std::string v2_epoch(int yy, int mo, int d, int h, int mi, double s, int flag,
                            const std::vector<std::string> &sats, const std::string &clock = "") {
    char b[64];
    std::snprintf(b, sizeof b, " %02d %2d %2d %2d %2d%11.7f  %1d%3zu", yy, mo, d, h, mi, s, flag,
                  sats.size());
    std::string line = b;
    for (std::size_t i = 0; i < sats.size(); ++i) {
        if (i > 0 && i % 12 == 0) line += "\n" + std::string(32, ' ');
        line += sats[i];
    }
    if (!clock.empty()) {
        // receiver clock offset in columns 69-80 of the first line
        const auto nl = line.find('\n');
        std::string first = nl == std::string::npos ? line : line.substr(0, nl);
        first.resize(68, ' ');
        first += clock;
        line = nl == std::string::npos ? first : first + line.substr(nl);
    }
    return line + "\n";
}

// Observation values, 5 per line (RINEX 2) or all on one line after the id (RINEX 3).
inline std::string obs_values(const std::vector<std::optional<double>> &v, int per_line,
                              const std::string &id = "") {
    std::string out = id;
    for (std::size_t i = 0; i < v.size(); ++i) {
        if (per_line > 0 && i > 0 && i % static_cast<std::size_t>(per_line) == 0) out += "\n";
        out += v[i] ? fmt("%14.3f", *v[i]) + "  " : std::string(16, ' ');
    }
    return out + "\n";
}

inline std::string v3_epoch(int y, int mo, int d, int h, int mi, double s, int flag, int n) {
    char b[64];
    std::snprintf(b, sizeof b, "> %4d %02d %02d %02d %02d%11.7f  %1d%3d", y, mo, d, h, mi, s, flag, n);
    return std::string(b) + "\n";
}

// 19-column Fortran numbers with a D exponent, as the IGS files write them.
inline std::string d19(double v) {
    std::string s = fmt("%19.12E", v);
    for (char &c : s)
        if (c == 'E') c = 'D';
    return s;
}

}  // namespace ut_test
