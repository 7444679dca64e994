#include "table_io.hpp"

#include "urbantrench_tools/safe_output.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <unistd.h>

namespace ut_report {

namespace {

// Splits one CSV line; honours double quotes so a quoted comma in a free-text field
// (a status message, say) does not shift the columns.
std::vector<std::string> split_csv_line(const std::string &line) {
    std::vector<std::string> fields;
    std::string field;
    bool quoted = false;
    for (std::size_t i = 0; i < line.size(); ++i) {
        const char c = line[i];
        if (quoted) {
            if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
                field += '"';
                ++i;
            } else if (c == '"') {
                quoted = false;
            } else {
                field += c;
            }
        } else if (c == '"') {
            quoted = true;
        } else if (c == ',') {
            fields.push_back(field);
            field.clear();
        } else {
            field += c;
        }
    }
    fields.push_back(field);
    return fields;
}

std::string trim(const std::string &s) {
    std::size_t b = 0, e = s.size();
    while (b < e && (s[b] == ' ' || s[b] == '\t')) ++b;
    while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t')) --e;
    return s.substr(b, e - b);
}

}  // namespace

CsvTable CsvTable::read(const std::string &path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error("cannot open " + path + ": " + std::strerror(errno));
    std::ostringstream buffer;
    buffer << in.rdbuf();
    return parse(buffer.str(), path);
}

CsvTable CsvTable::parse(const std::string &text, const std::string &source_name) {
    CsvTable table;
    table.source_ = source_name;
    std::istringstream in(text);
    std::string line;
    std::size_t line_number = 0;
    bool have_header = false;
    while (std::getline(in, line)) {
        ++line_number;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (line.empty()) continue;
        std::vector<std::string> fields = split_csv_line(line);
        for (std::string &f : fields) f = trim(f);
        if (!have_header) {
            if (!fields.empty() && fields[0].size() >= 3 && fields[0].compare(0, 3, "\xEF\xBB\xBF") == 0)
                fields[0].erase(0, 3);
            table.header_ = fields;
            for (std::size_t i = 0; i < fields.size(); ++i) table.column_index_[fields[i]] = i;
            have_header = true;
            continue;
        }
        if (fields.size() != table.header_.size()) {
            throw std::runtime_error(source_name + ":" + std::to_string(line_number) + ": " +
                                     std::to_string(fields.size()) + " fields, header has " +
                                     std::to_string(table.header_.size()));
        }
        table.rows_.push_back(std::move(fields));
    }
    if (!have_header) throw std::runtime_error(source_name + ": empty file (no header line)");
    return table;
}

std::size_t CsvTable::column(const std::string &name) const {
    const auto it = column_index_.find(name);
    if (it == column_index_.end()) throw std::runtime_error(source_ + ": no column '" + name + "'");
    return it->second;
}

double CsvTable::number(std::size_t row, std::size_t col) const {
    const std::string &s = rows_[row][col];
    if (s.empty()) return std::nan("");
    char *end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (end == s.c_str() || *end != '\0' || !std::isfinite(v)) {
        throw std::runtime_error(source_ + ": row " + std::to_string(row + 2) + ", column '" + header_[col] +
                                 "': '" + s + "' is not a number");
    }
    return v;
}

std::string temp_path_beside(const std::string &final_path) {
    std::string target;
    if (const std::string e = ut::io::check_output_path(final_path, &target); !e.empty())
        throw std::runtime_error(e);
    const auto slash = target.find_last_of('/');
    const std::string temp = (slash == std::string::npos ? std::string() : target.substr(0, slash + 1)) + "." +
                             target.substr(slash == std::string::npos ? 0 : slash + 1) + ".tmp" +
                             std::to_string(static_cast<long>(::getpid()));
    if (!ut::io::register_temp(temp)) throw std::runtime_error("too many temporary files open for " + final_path);
    return temp;
}

void commit_temp_file(const std::string &temp_path, const std::string &final_path) {
    std::string target;
    std::string refused = ut::io::check_output_path(final_path, &target);
    if (refused.empty() && std::rename(temp_path.c_str(), target.c_str()) != 0)
        refused = "cannot rename " + temp_path + " to " + target + ": " + std::strerror(errno);
    if (!refused.empty()) std::remove(temp_path.c_str());
    ut::io::unregister_temp(temp_path);
    if (!refused.empty()) throw std::runtime_error(refused);
}

void write_file_atomic(const std::string &path, const std::string &content) {
    ut::io::AtomicFile out;
    if (const std::string e = out.open(path); !e.empty()) throw std::runtime_error(e);
    out.stream() << content;
    if (const std::string e = out.commit(); !e.empty()) throw std::runtime_error(e);
}

double percentile(std::vector<double> values, double p) {
    if (values.empty()) return std::nan("");
    std::sort(values.begin(), values.end());
    const double rank = p / 100.0 * static_cast<double>(values.size() - 1);
    const std::size_t lo = static_cast<std::size_t>(std::floor(rank));
    const std::size_t hi = std::min(lo + 1, values.size() - 1);
    const double frac = rank - static_cast<double>(lo);
    return values[lo] + frac * (values[hi] - values[lo]);
}

std::string format_fixed(double value, int digits) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", digits, value);
    return buf;
}

std::string json_number(double value, int digits) {
    return std::isfinite(value) ? format_fixed(value, digits) : "null";
}

std::string csv_number(double value, int digits) {
    return std::isfinite(value) ? format_fixed(value, digits) : "";
}

std::string json_string(const std::string &text) {
    std::string out = "\"";
    for (const char c : text) {
        switch (c) {
            case '"':
                out += "\\\"";
                break;
            case '\\':
                out += "\\\\";
                break;
            case '\n':
                out += "\\n";
                break;
            case '\t':
                out += "\\t";
                break;
            case '\r':
                out += "\\r";
                break;
            default:
                if (static_cast<unsigned char>(c) < 0x20) {
                    char buf[8];
                    std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(c));
                    out += buf;
                } else {
                    out += c;
                }
        }
    }
    return out + "\"";
}

}  // namespace ut_report
