// Small file helpers shared by the report tools: a header-addressed CSV reader, atomic
// writers, and the percentile definition every table of the report uses.
#pragma once

#include <cstddef>
#include <map>
#include <string>
#include <vector>

namespace ut_report {

// A CSV file read whole: one header line, then rows. Fields are kept as text; numeric
// access returns NaN for an empty field so "not available" never turns into 0.
class CsvTable {
  public:
    // Throws std::runtime_error with the path and line on an unreadable file or a row
    // whose field count differs from the header's.
    static CsvTable read(const std::string &path);
    static CsvTable parse(const std::string &text, const std::string &source_name);

    bool has_column(const std::string &name) const { return column_index_.count(name) != 0; }
    // Index of a column; throws std::runtime_error naming the file when it is absent.
    std::size_t column(const std::string &name) const;
    std::size_t row_count() const { return rows_.size(); }
    const std::string &text(std::size_t row, std::size_t col) const { return rows_[row][col]; }
    // NaN for an empty field; throws std::runtime_error for text that is not a number.
    double number(std::size_t row, std::size_t col) const;
    const std::string &source() const { return source_; }

  private:
    std::string source_;
    std::vector<std::string> header_;
    std::map<std::string, std::size_t> column_index_;
    std::vector<std::vector<std::string>> rows_;
};

// Writes the file through a temporary in the same folder and rename(), so a reader never
// sees half a file (ut::io::AtomicFile). Throws std::runtime_error on failure (the temporary
// is removed), and for a path that is not a regular file or a new name (a device, FIFO,
// socket, folder); a symlink to a regular file is replaced at its target.
void write_file_atomic(const std::string &path, const std::string &content);

// A temporary path beside `final_path` (at its link target for a symlink), registered for
// removal on SIGINT/SIGTERM, for writers (Cairo) that want a file name. Throws
// std::runtime_error when final_path may not be replaced (see write_file_atomic).
std::string temp_path_beside(const std::string &final_path);
// Renames temp onto final_path's target and unregisters it; throws std::runtime_error (and
// removes temp) on failure.
void commit_temp_file(const std::string &temp_path, const std::string &final_path);

// Percentile by linear interpolation between closest ranks (Hyndman & Fan type 7, the
// NumPy / R default): rank h = p/100 * (n-1) on the sorted values, interpolated between
// floor(h) and ceil(h). NaN for an empty input. p in [0, 100].
double percentile(std::vector<double> values, double p);

// Shortest text that reads back to the same double is overkill in a report: fixed digits.
std::string format_fixed(double value, int digits);
// JSON and CSV helpers: NaN becomes null / empty (the file contracts never write NaN).
std::string json_number(double value, int digits);
std::string csv_number(double value, int digits);
std::string json_string(const std::string &text);

}  // namespace ut_report
