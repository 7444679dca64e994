// libFuzzer target: the RINEX observation reader must never crash, hang or read out
// of bounds, whatever the bytes; "not RINEX at all" is its only exception.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "ut/gnss/rinex_obs.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    const std::string text(reinterpret_cast<const char *>(data), size);
    try {
        ut::gnss::Diagnostics d;
        const ut::gnss::ObsFile f = ut::gnss::parse_rinex_obs_text(text, {}, &d);
        for (const auto &e : f.epochs)
            for (const auto &s : e.sats)
                if (!(s.pseudorange_m > 0.0)) __builtin_trap();  // the reader promises finite ranges
        (void)d.summary();
    } catch (const std::runtime_error &) {
    }
    return 0;
}
