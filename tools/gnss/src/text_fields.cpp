#include "text_fields.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>

namespace ut::gnss::detail {

std::string_view columns(std::string_view line, std::size_t start, std::size_t width) {
    if (start >= line.size()) return {};
    return line.substr(start, width);
}

std::string_view trim(std::string_view s) {
    std::size_t b = 0;
    while (b < s.size() && (s[b] == ' ' || s[b] == '\t' || s[b] == '\r' || s[b] == '\n')) ++b;
    std::size_t e = s.size();
    while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t' || s[e - 1] == '\r' || s[e - 1] == '\n')) --e;
    return s.substr(b, e - b);
}

Field parse_double(std::string_view text, double *out) {
    const std::string_view t = trim(text);
    if (t.empty()) return Field::Blank;
    if (t.size() > 64) return Field::Bad;
    char buf[72];
    std::size_t n = 0;
    for (char c : t) {
        if (c == 'D' || c == 'd') c = 'E';
        // Only characters of a decimal number: strtod would accept "inf", "nan", hex.
        const bool ok = (c >= '0' && c <= '9') || c == '.' || c == '+' || c == '-' || c == 'E' || c == 'e';
        if (!ok) return Field::Bad;
        buf[n++] = c;
    }
    buf[n] = '\0';
    char *end = nullptr;
    errno = 0;
    const double v = std::strtod(buf, &end);
    if (end != buf + n || errno == ERANGE || !std::isfinite(v)) return Field::Bad;
    *out = v;
    return Field::Ok;
}

Field parse_int(std::string_view text, long long *out) {
    const std::string_view t = trim(text);
    if (t.empty()) return Field::Blank;
    if (t.size() > 18) return Field::Bad;
    long long v = 0;
    std::size_t i = 0;
    bool neg = false;
    if (t[0] == '-' || t[0] == '+') {
        neg = t[0] == '-';
        i = 1;
    }
    if (i == t.size()) return Field::Bad;
    for (; i < t.size(); ++i) {
        if (t[i] < '0' || t[i] > '9') return Field::Bad;
        v = v * 10 + (t[i] - '0');
    }
    *out = neg ? -v : v;
    return Field::Ok;
}

std::string_view header_label(std::string_view line) {
    return trim(columns(line, 60, 20));
}

void strip_cr(std::string &line) {
    while (!line.empty() && (line.back() == '\r' || line.back() == '\n')) line.pop_back();
}

}  // namespace ut::gnss::detail
