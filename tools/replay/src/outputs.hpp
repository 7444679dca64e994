// Output files written atomically: a temporary file in the same folder, renamed over
// the final name only when everything was written.
#pragma once

#include <fstream>
#include <string>

namespace ut::replay {

class AtomicFile {
  public:
    explicit AtomicFile(const std::string &path);
    ~AtomicFile();  // removes the temporary file unless commit() succeeded
    AtomicFile(const AtomicFile &) = delete;
    AtomicFile &operator=(const AtomicFile &) = delete;

    bool ok() const { return static_cast<bool>(out_); }
    std::ofstream &stream() { return out_; }
    // Flushes, closes and renames; false (and errno kept) on any failure.
    bool commit();
    const std::string &path() const { return path_; }

  private:
    std::string path_, tmp_;
    std::ofstream out_;
    bool committed_ = false;
};

// "%.*f" of v, or "" for a NaN/inf (the CSV contract: empty = not available).
std::string fmt(double v, int decimals);
// JSON number or null.
std::string json_num(double v, int decimals);

}  // namespace ut::replay
