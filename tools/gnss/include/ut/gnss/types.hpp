// Shared vocabulary of the GNSS tools: systems, satellite ids, GPS time and the
// warning log every reader fills instead of throwing on a bad line.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace ut::gnss {

// The letter is the RINEX 3 system identifier.
enum class System : char {
    Gps = 'G',
    Glonass = 'R',
    Galileo = 'E',
    Beidou = 'C',
    Qzss = 'J',
    Sbas = 'S',
    Irnss = 'I',
};

// Returns the system for a RINEX letter ('G', 'R', ...; ' ' is GPS as RINEX 2 allows),
// std::nullopt for anything else.
std::optional<System> system_from_letter(char letter);
inline char system_letter(System s) {
    return static_cast<char>(s);
}
// "GPS", "GLONASS", "Galileo", "BeiDou", "QZSS", "SBAS", "IRNSS".
const char *system_name(System s);

// A satellite: system + PRN (slot number for GLONASS), printed as "G05", "R12", "C03".
struct SatId {
    System system = System::Gps;
    int prn = 0;  // 1..99

    std::string str() const;
    // Parses "G05", "G 5", "R12", " 5" (RINEX 2: blank = GPS). nullopt if malformed.
    static std::optional<SatId> parse(std::string_view text);

    friend bool operator==(const SatId &a, const SatId &b) { return a.system == b.system && a.prn == b.prn; }
    friend bool operator!=(const SatId &a, const SatId &b) { return !(a == b); }
    friend bool operator<(const SatId &a, const SatId &b) {
        return a.system != b.system ? a.system < b.system : a.prn < b.prn;
    }
};

inline constexpr double kSecondsPerWeek = 604800.0;
inline constexpr double kSecondsPerDay = 86400.0;
inline constexpr int kBdtWeekOffset = 1356;  // BDT week 0 starts at GPS week 1356
inline constexpr double kBdtMinusGpst_s = -14.0;

// GPS time (GPST) as week + seconds of week. Every time in these tools is GPST;
// readers convert UTC (GLONASS), BDT and GST on input.
struct GpsTime {
    int week = 0;
    double tow_s = 0.0;  // [0, 604800) after normalise()

    // From a calendar date that is already in the GPS time scale (no leap seconds).
    static GpsTime from_calendar(int year, int month, int day, int hour, int minute, double second);
    // Seconds since the GPS epoch (1980-01-06); ~1e-7 s resolution, enough for orbits.
    double seconds() const { return week * kSecondsPerWeek + tow_s; }
    GpsTime plus_seconds(double dt_s) const;
    GpsTime normalised() const;

    friend double operator-(const GpsTime &a, const GpsTime &b) {
        return (a.week - b.week) * kSecondsPerWeek + (a.tow_s - b.tow_s);
    }
    friend bool operator<(const GpsTime &a, const GpsTime &b) { return (a - b) < 0.0; }
};

// GPST - UTC in whole seconds at a GPS time (table of leap seconds to 2017-01-01).
int gps_minus_utc_s(const GpsTime &t);
// Converts a UTC calendar instant to GPST with the leap-second table (or leap_s if >= 0).
GpsTime gps_from_utc(int year, int month, int day, int hour, int minute, double second, int leap_s = -1);

// One skipped or doubtful piece of an input file.
struct Warning {
    std::size_t line = 0;  // 1-based line number in the file, 0 if not tied to a line
    std::string message;
};

// The readers never throw on content: each problem is counted here and the reader
// carries on with the next record. Only the first kMaxStored messages are kept.
struct Diagnostics {
    static constexpr std::size_t kMaxStored = 200;
    std::string source;  // file name, for messages
    std::size_t warning_count = 0;
    std::vector<Warning> warnings;

    void warn(std::size_t line, std::string message);
    // "file:line: message" lines, then "... N more" when more were counted than stored.
    std::string summary(std::size_t max_lines = 20) const;
};

}  // namespace ut::gnss
