#include "ut/gnss/types.hpp"

#include <cmath>
#include <cstdio>

namespace ut::gnss {

std::optional<System> system_from_letter(char letter) {
    switch (letter) {
        case 'G':
        case ' ':
            return System::Gps;
        case 'R':
            return System::Glonass;
        case 'E':
            return System::Galileo;
        case 'C':
            return System::Beidou;
        case 'J':
            return System::Qzss;
        case 'S':
            return System::Sbas;
        case 'I':
            return System::Irnss;
        default:
            return std::nullopt;
    }
}

const char *system_name(System s) {
    switch (s) {
        case System::Gps:
            return "GPS";
        case System::Glonass:
            return "GLONASS";
        case System::Galileo:
            return "Galileo";
        case System::Beidou:
            return "BeiDou";
        case System::Qzss:
            return "QZSS";
        case System::Sbas:
            return "SBAS";
        case System::Irnss:
            return "IRNSS";
    }
    return "unknown";
}

std::string SatId::str() const {
    char buf[8];
    std::snprintf(buf, sizeof buf, "%c%02d", system_letter(system), prn % 100);
    return buf;
}

std::optional<SatId> SatId::parse(std::string_view text) {
    if (text.empty() || text.size() > 3) return std::nullopt;
    std::string_view digits = text;
    System sys = System::Gps;
    if (text.size() == 3 || (text[0] < '0' || text[0] > '9')) {
        const auto s = system_from_letter(text[0]);
        if (!s) return std::nullopt;
        sys = *s;
        digits = text.substr(1);
    }
    int prn = 0;
    int seen = 0;
    for (char c : digits) {
        if (c == ' ') {
            if (seen) return std::nullopt;  // "G5 " is not a PRN
            continue;
        }
        if (c < '0' || c > '9') return std::nullopt;
        prn = prn * 10 + (c - '0');
        ++seen;
    }
    if (!seen || prn < 1) return std::nullopt;
    // SBAS PRN 120-158 appear as S20-S58 in RINEX, so two digits are enough.
    return SatId{sys, prn};
}

namespace {
// Days from 1970-01-01 of a proleptic Gregorian date (Howard Hinnant's algorithm).
long long days_from_civil(int y, int m, int d) {
    y -= m <= 2;
    const long long era = (y >= 0 ? y : y - 399) / 400;
    const long long yoe = y - era * 400;
    const long long doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
    const long long doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    return era * 146097 + doe - 719468;
}
constexpr long long kGpsEpochDays = 3657;  // 1980-01-06 from 1970-01-01

struct Leap {
    int year, month, day, gps_minus_utc_s;
};
// Leap seconds inserted since the GPS epoch (GPST - UTC from that date on).
constexpr Leap kLeaps[] = {{1981, 7, 1, 1},  {1982, 7, 1, 2},  {1983, 7, 1, 3},  {1985, 7, 1, 4},
                           {1988, 1, 1, 5},  {1990, 1, 1, 6},  {1991, 1, 1, 7},  {1992, 7, 1, 8},
                           {1993, 7, 1, 9},  {1994, 7, 1, 10}, {1996, 1, 1, 11}, {1997, 7, 1, 12},
                           {1999, 1, 1, 13}, {2006, 1, 1, 14}, {2009, 1, 1, 15}, {2012, 7, 1, 16},
                           {2015, 7, 1, 17}, {2017, 1, 1, 18}};
}  // namespace

GpsTime GpsTime::from_calendar(int year, int month, int day, int hour, int minute, double second) {
    const long long days = days_from_civil(year, month, day) - kGpsEpochDays;
    const long long week = days >= 0 ? days / 7 : (days - 6) / 7;
    const long long dow = days - week * 7;
    GpsTime t;
    t.week = static_cast<int>(week);
    t.tow_s = static_cast<double>(dow) * kSecondsPerDay + hour * 3600.0 + minute * 60.0 + second;
    return t.normalised();
}

GpsTime GpsTime::normalised() const {
    GpsTime t = *this;
    if (!std::isfinite(t.tow_s)) return t;
    const double wk = std::floor(t.tow_s / kSecondsPerWeek);
    if (wk != 0.0 && std::fabs(wk) < 1e6) {
        t.week += static_cast<int>(wk);
        t.tow_s -= wk * kSecondsPerWeek;
    }
    return t;
}

GpsTime GpsTime::plus_seconds(double dt_s) const {
    GpsTime t = *this;
    t.tow_s += dt_s;
    return t.normalised();
}

int gps_minus_utc_s(const GpsTime &t) {
    int leap = 0;
    for (const Leap &l : kLeaps) {
        // The leap second applies from UTC midnight, which is GPST midnight + previous offset.
        const GpsTime at =
            GpsTime::from_calendar(l.year, l.month, l.day, 0, 0, 0.0).plus_seconds(l.gps_minus_utc_s - 1);
        if (!(t < at)) leap = l.gps_minus_utc_s;
    }
    return leap;
}

GpsTime gps_from_utc(int year, int month, int day, int hour, int minute, double second, int leap_s) {
    const GpsTime as_if_gps = GpsTime::from_calendar(year, month, day, hour, minute, second);
    if (leap_s >= 0) return as_if_gps.plus_seconds(leap_s);
    int leap = 0;
    for (const Leap &l : kLeaps) {
        if (!(as_if_gps < GpsTime::from_calendar(l.year, l.month, l.day, 0, 0, 0.0)))
            leap = l.gps_minus_utc_s;
    }
    return as_if_gps.plus_seconds(leap);
}

void Diagnostics::warn(std::size_t line, std::string message) {
    ++warning_count;
    if (warnings.size() < kMaxStored) warnings.push_back(Warning{line, std::move(message)});
}

std::string Diagnostics::summary(std::size_t max_lines) const {
    std::string out;
    std::size_t shown = 0;
    for (const Warning &w : warnings) {
        if (shown == max_lines) break;
        out += source.empty() ? std::string("input") : source;
        if (w.line) out += ":" + std::to_string(w.line);
        out += ": " + w.message + "\n";
        ++shown;
    }
    if (warning_count > shown) out += "... " + std::to_string(warning_count - shown) + " more warnings\n";
    return out;
}

}  // namespace ut::gnss
