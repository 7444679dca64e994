// File helpers for the report tests: a fresh folder per test, whole-file reads, a PNG
// header reader and an XML well-formedness check, written here without the code under test.
#pragma once

#include <cstdint>
#include <string>

namespace ut_report_test {

// A new empty folder under the gtest temp dir; unique per call.
std::string make_temp_dir(const std::string &tag);
void write_text(const std::string &path, const std::string &text);
std::string read_text(const std::string &path);
bool file_exists(const std::string &path);

struct PngHeader {
    bool valid = false;
    std::uint32_t width = 0, height = 0;
};
// Reads the 8-byte signature and the IHDR chunk (PNG spec, section 11.2.2).
PngHeader read_png_header(const std::string &path);

// Basic XML check: every tag closed in order, comments/CDATA/PIs skipped, one root.
// Returns the root element name, or "" when the text is not well formed.
std::string xml_root_if_well_formed(const std::string &text);

}  // namespace ut_report_test
