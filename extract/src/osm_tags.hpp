// The hstore-like other_tags field of GDAL's OSM driver: "k"=>"v","k2"=>"v2".
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace ut {
namespace extract {

class OsmTags {
  public:
    explicit OsmTags(const std::string &text) { parse(text); }
    bool has(const std::string &key) const {
        for (const auto &kv : tags_)
            if (kv.first == key) return true;
        return false;
    }
    // Value of key, empty if absent.
    std::string get(const std::string &key) const {
        for (const auto &kv : tags_)
            if (kv.first == key) return kv.second;
        return std::string();
    }

  private:
    std::vector<std::pair<std::string, std::string>> tags_;

    // Reads a quoted string at s[pos] (backslash escapes), advancing pos; false if malformed.
    static bool quoted(const std::string &s, size_t &pos, std::string &out) {
        if (pos >= s.size() || s[pos] != '"') return false;
        ++pos;
        out.clear();
        while (pos < s.size()) {
            char c = s[pos++];
            if (c == '\\' && pos < s.size()) {
                out += s[pos++];
            } else if (c == '"') {
                return true;
            } else {
                out += c;
            }
        }
        return false;
    }

    void parse(const std::string &s) {
        size_t pos = 0;
        while (pos < s.size()) {
            while (pos < s.size() && (s[pos] == ',' || s[pos] == ' ')) ++pos;
            if (pos >= s.size()) break;
            std::string key, value;
            if (!quoted(s, pos, key)) return;
            if (s.compare(pos, 2, "=>") != 0) return;
            pos += 2;
            if (!quoted(s, pos, value)) return;
            tags_.emplace_back(std::move(key), std::move(value));
        }
    }
};

}  // namespace extract
}  // namespace ut
