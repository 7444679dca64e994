// libFuzzer target: the truth reader (point3, geodetic CSV, ECEF CSV) and interpolation.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "ut/gnss/truth.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    std::istringstream in(std::string(reinterpret_cast<const char *>(data), size));
    ut::gnss::TruthReadOptions o;
    o.point3_start = ut::gnss::GpsTime{1900, 126641.7};
    ut::gnss::Diagnostics d;
    const ut::gnss::Truth t = ut::gnss::parse_truth(in, o, &d);
    for (const auto &s : t.samples) (void)t.position_at(s.time.plus_seconds(0.05));
    return 0;
}
