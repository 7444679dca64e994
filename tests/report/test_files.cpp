#include "test_files.hpp"

#include "plot_common.hpp"

#include "common/temp_dir.hpp"

#include <filesystem>
#include <mutex>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>
#include <sys/stat.h>

namespace ut_report_test {

namespace {

// Removes the folders the tests made once the whole program is done, so a failing test's
// files stay readable while it runs and /tmp does not fill up across runs.
class TempDirCleanup : public ::testing::Environment {
  public:
    void add(const std::string &dir) {
        std::lock_guard<std::mutex> lock(mutex_);
        dirs_.push_back(dir);
    }
    void TearDown() override {
        ut_report::release_font_caches();  // after the last drawing; LeakSanitizer flags the caches otherwise
        if (::testing::UnitTest::GetInstance()->failed_test_count() > 0) return;  // keep evidence
        for (const std::string &d : dirs_) {
            std::error_code ec;
            std::filesystem::remove_all(d, ec);
        }
    }

  private:
    std::mutex mutex_;
    std::vector<std::string> dirs_;
};

TempDirCleanup *cleanup() {
    static TempDirCleanup *env =
        static_cast<TempDirCleanup *>(::testing::AddGlobalTestEnvironment(new TempDirCleanup));
    return env;
}

}  // namespace

std::string make_temp_dir(const std::string &tag) {
    const std::string dir = ut_test::make_temp_dir("report_" + tag);  // throws when it cannot
    cleanup()->add(dir);
    return dir;
}

void write_text(const std::string &path, const std::string &text) {
    std::ofstream out(path, std::ios::binary);
    if (!out) throw std::runtime_error("test cannot write " + path);
    out << text;
}

std::string read_text(const std::string &path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

bool file_exists(const std::string &path) {
    struct stat st {};
    return ::stat(path.c_str(), &st) == 0;
}

PngHeader read_png_header(const std::string &path) {
    PngHeader h;
    const std::string bytes = read_text(path);
    static const unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
    if (bytes.size() < 24) return h;
    for (int i = 0; i < 8; ++i)
        if (static_cast<unsigned char>(bytes[static_cast<std::size_t>(i)]) != kSignature[i]) return h;
    if (bytes.compare(12, 4, "IHDR") != 0) return h;
    const auto be32 = [&](std::size_t at) {
        std::uint32_t v = 0;
        for (std::size_t i = 0; i < 4; ++i) v = (v << 8) | static_cast<unsigned char>(bytes[at + i]);
        return v;
    };
    h.width = be32(16);
    h.height = be32(20);
    h.valid = true;
    return h;
}

std::string xml_root_if_well_formed(const std::string &text) {
    std::vector<std::string> open;
    std::string root;
    std::size_t i = 0;
    while ((i = text.find('<', i)) != std::string::npos) {
        if (text.compare(i, 4, "<!--") == 0) {
            const std::size_t e = text.find("-->", i);
            if (e == std::string::npos) return "";
            i = e + 3;
            continue;
        }
        if (text.compare(i, 9, "<![CDATA[") == 0) {
            const std::size_t e = text.find("]]>", i);
            if (e == std::string::npos) return "";
            i = e + 3;
            continue;
        }
        const std::size_t end = text.find('>', i);
        if (end == std::string::npos) return "";
        const std::string tag = text.substr(i + 1, end - i - 1);
        i = end + 1;
        if (tag.empty()) return "";
        if (tag[0] == '?' || tag[0] == '!') continue;  // <?xml ...?>, <!DOCTYPE ...>
        if (tag[0] == '/') {
            const std::string name = tag.substr(1, tag.find_first_of(" \t\r\n", 1) - 1);
            if (open.empty() || open.back() != name) return "";
            open.pop_back();
            continue;
        }
        const std::string name = tag.substr(0, tag.find_first_of(" \t\r\n/"));
        if (open.empty()) {
            if (!root.empty()) return "";  // a second root element
            root = name;
        }
        if (tag.back() != '/') open.push_back(name);
    }
    return open.empty() ? root : "";
}

}  // namespace ut_report_test
