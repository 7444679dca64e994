#include "outputs.hpp"

#include <cmath>
#include <cstdio>
#include <unistd.h>

namespace ut::replay {

AtomicFile::AtomicFile(const std::string &path) : path_(path) {
    const auto slash = path.find_last_of('/');
    const std::string dir = slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
    const std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
    tmp_ = dir + "." + name + ".tmp." + std::to_string(static_cast<long>(getpid()));
    out_.open(tmp_, std::ios::out | std::ios::trunc);
}

AtomicFile::~AtomicFile() {
    if (!committed_) {
        if (out_.is_open()) out_.close();
        std::remove(tmp_.c_str());
    }
}

bool AtomicFile::commit() {
    out_.flush();
    const bool good = static_cast<bool>(out_);
    out_.close();
    if (!good || out_.fail()) return false;
    if (std::rename(tmp_.c_str(), path_.c_str()) != 0) return false;
    committed_ = true;
    return true;
}

std::string fmt(double v, int decimals) {
    if (!std::isfinite(v)) return std::string();
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
    return buf;
}

std::string json_num(double v, int decimals) {
    const std::string s = fmt(v, decimals);
    return s.empty() ? std::string("null") : s;
}

}  // namespace ut::replay
