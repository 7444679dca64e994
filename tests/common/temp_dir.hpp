// The tests' one temporary folder: made fresh under $TMPDIR (else the system's temporary
// directory) with mkdtemp, so two tests never share one; removed with everything in it when
// the object goes. When no folder can be made the constructor throws, and the test fails:
// there is no fallback to a shared folder that the destructor would then empty.
#pragma once

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <unistd.h>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

namespace ut_test {

// A new folder ut_TAG_XXXXXX, empty, only this process's; the caller removes it (TempDir
// below does). Throws when none can be made, never returns an empty or shared path.
inline std::string make_temp_dir(const std::string &tag) {
    const char *base = std::getenv("TMPDIR");
    std::string tmpl = (base && *base ? std::string(base) : std::filesystem::temp_directory_path().string()) +
                       "/ut_" + tag + "_XXXXXX";
    if (::mkdtemp(&tmpl[0]) == nullptr)
        throw std::runtime_error("cannot create a temporary folder from " + tmpl + ": " + std::strerror(errno));
    return tmpl;
}

class TempDir {
  public:
    // tag: part of the folder's name, to tell whose it is when one is left behind.
    explicit TempDir(const std::string &tag = "test") : path_(make_temp_dir(tag)) {}
    ~TempDir() {
        std::error_code ec;
        std::filesystem::remove_all(path_, ec);
    }
    TempDir(const TempDir &) = delete;
    TempDir &operator=(const TempDir &) = delete;

    const std::string &path() const { return path_; }
    std::string file(const std::string &name) const { return path_ + "/" + name; }
    // The names in the folder (not recursive), in no particular order.
    std::vector<std::string> list() const {
        std::vector<std::string> out;
        std::error_code ec;
        for (const auto &entry : std::filesystem::directory_iterator(path_, ec))
            out.push_back(entry.path().filename().string());
        return out;
    }

  private:
    std::string path_;
};

}  // namespace ut_test
