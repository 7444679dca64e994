// libFuzzer target: the extractor's attribute parsing (heights, min heights, levels, OSM
// other_tags, tunnel flags, road-class lists). The input is split at newlines into the
// values a feature would carry; every parser must return in range or refuse.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "attributes.hpp"
#include "osm_tags.hpp"
#include "urbantrench/extract/layers.hpp"

namespace ux = ut::extract;

namespace {

void check(bool ok) {
    if (!ok) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    const std::string text(reinterpret_cast<const char *>(data), size);
    std::vector<std::string> fields;
    size_t start = 0;
    for (;;) {
        const size_t nl = text.find('\n', start);
        fields.push_back(text.substr(start, nl == std::string::npos ? std::string::npos : nl - start));
        if (nl == std::string::npos) break;
        start = nl + 1;
    }
    for (const std::string &f : fields) {
        double h = -1.0;
        if (ux::parse_height_m(f, h)) check(std::isfinite(h) && h > 0.0 && h <= 1000.0);
        double mh = -1.0;
        if (ux::parse_min_height_m(f, mh)) check(std::isfinite(mh) && mh >= 0.0 && mh <= 1000.0);
        // A height is a valid bottom too.
        if (ux::parse_height_m(f, h)) check(ux::parse_min_height_m(f, mh) && mh == h);
        double levels = -1.0;
        if (ux::parse_levels(f, levels)) check(std::isfinite(levels) && levels > 0.0 && levels <= 500.0);

        const ux::OsmTags tags(f);
        const std::string height_tag = tags.get("height");
        if (!height_tag.empty()) check(tags.has("height"));
        if (ux::parse_height_m(tags.get("height"), h)) check(h > 0.0 && h <= 1000.0);
        (void)ux::is_tunnel_value(tags.get("tunnel"));
        (void)ux::is_tunnel_value(f);

        for (const std::string &cls : ux::parse_road_classes(f)) {
            check(!cls.empty());
            check(cls.find(',') == std::string::npos);
            check(!std::isspace(static_cast<unsigned char>(cls.front())) &&
                  !std::isspace(static_cast<unsigned char>(cls.back())));
        }
    }
    return 0;
}
