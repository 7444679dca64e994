// Parsing attribute values: heights, levels, tunnel flags, road-class lists.
#include "attributes.hpp"

#include <cctype>
#include <cmath>
#include <cstdlib>

#include "urbantrench/extract/layers.hpp"

namespace ut {
namespace extract {

namespace {

std::string trim(const std::string &s) {
    size_t b = 0, e = s.size();
    while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
    while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
    return s.substr(b, e - b);
}

std::string lower(std::string s) {
    for (char &c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

// Reads a plain decimal number ("12", "12.5", "12,5") at s[pos...]; advances pos.
bool read_number(const std::string &s, size_t &pos, double &value) {
    size_t start = pos;
    std::string digits;
    bool seen_digit = false, seen_sep = false;
    while (pos < s.size()) {
        char c = s[pos];
        if (std::isdigit(static_cast<unsigned char>(c))) {
            digits += c;
            seen_digit = true;
        } else if ((c == '.' || c == ',') && !seen_sep) {
            digits += '.';
            seen_sep = true;
        } else {
            break;
        }
        ++pos;
    }
    if (!seen_digit) {
        pos = start;
        return false;
    }
    value = std::strtod(digits.c_str(), nullptr);
    return std::isfinite(value);
}

void skip_space(const std::string &s, size_t &pos) {
    while (pos < s.size() && std::isspace(static_cast<unsigned char>(s[pos]))) ++pos;
}

// A length in metres, feet or feet and inches; any finite value >= 0.
bool parse_length_m(const std::string &text, double &length_m) {
    const std::string s = lower(trim(text));
    size_t pos = 0;
    double value = 0.0;
    if (!read_number(s, pos, value)) return false;
    skip_space(s, pos);
    const std::string unit = trim(s.substr(pos));
    double metres = 0.0;
    if (unit.empty() || unit == "m" || unit == "meter" || unit == "meters" || unit == "metre" ||
        unit == "metres") {
        metres = value;
    } else if (unit == "'" || unit == "ft" || unit == "feet" || unit == "foot") {
        metres = value * 0.3048;
    } else if (unit[0] == '\'') {
        // feet and inches: 12'6"
        size_t p2 = 1;
        std::string rest = unit;
        skip_space(rest, p2);
        double inches = 0.0;
        if (!read_number(rest, p2, inches)) return false;
        skip_space(rest, p2);
        const std::string tail = rest.substr(p2);
        if (tail != "\"" && tail != "''" && tail != "in") return false;
        metres = value * 0.3048 + inches * 0.0254;
    } else {
        return false;
    }
    if (!std::isfinite(metres) || metres < 0.0) return false;
    length_m = metres;
    return true;
}

}  // namespace

bool parse_height_m(const std::string &text, double &height_m) {
    double metres = 0.0;
    if (!parse_length_m(text, metres) || !(metres > 0.0) || metres > 1000.0) return false;
    height_m = metres;
    return true;
}

bool parse_min_height_m(const std::string &text, double &min_height_m) {
    double metres = 0.0;
    if (!parse_length_m(text, metres) || metres > 1000.0) return false;
    min_height_m = metres;
    return true;
}

bool parse_levels(const std::string &text, double &levels) {
    const std::string s = trim(text);
    size_t pos = 0;
    double value = 0.0;
    if (!read_number(s, pos, value)) return false;
    if (pos != s.size()) return false;
    if (!(value > 0.0) || value > 500.0) return false;
    levels = value;
    return true;
}

bool is_tunnel_value(const std::string &value) {
    const std::string v = trim(value);
    return !v.empty() && v != "no" && v != "building_passage" && v != "bridge" && v != "ford";
}

std::vector<std::string> parse_road_classes(const std::string &text) {
    std::vector<std::string> out;
    size_t start = 0;
    for (;;) {
        const size_t comma = text.find(',', start);
        const std::string item =
            trim(text.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
        if (!item.empty()) out.push_back(item);
        if (comma == std::string::npos) break;
        start = comma + 1;
    }
    return out;
}

}  // namespace extract
}  // namespace ut
