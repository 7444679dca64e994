// Fixed-column field access for RINEX-like text: never reads past the line, accepts
// Fortran 'D' exponents, and tells blank apart from malformed.
#pragma once

#include <string>
#include <string_view>

namespace ut::gnss::detail {

enum class Field { Ok, Blank, Bad };

// The columns [start, start+width) of line, clipped to its length.
std::string_view columns(std::string_view line, std::size_t start, std::size_t width);
std::string_view trim(std::string_view s);
// Parses a number (optionally with D/d exponent); Blank for all spaces or missing columns.
Field parse_double(std::string_view text, double *out);
Field parse_int(std::string_view text, long long *out);
inline Field double_at(std::string_view line, std::size_t start, std::size_t width, double *out) {
    return parse_double(columns(line, start, width), out);
}
inline Field int_at(std::string_view line, std::size_t start, std::size_t width, long long *out) {
    return parse_int(columns(line, start, width), out);
}
// The header label in columns 61-80, trimmed.
std::string_view header_label(std::string_view line);
// Removes a trailing '\r' (files written on Windows).
void strip_cr(std::string &line);

}  // namespace ut::gnss::detail
