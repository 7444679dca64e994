// libFuzzer target: the RINEX navigation reader, and the orbit code on whatever
// records it accepts (a corrupt but accepted record must not crash the orbits either).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "ut/gnss/corrections.hpp"
#include "ut/gnss/ephemeris.hpp"
#include "ut/gnss/rinex_nav.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    const std::string text(reinterpret_cast<const char *>(data), size);
    try {
        ut::gnss::Diagnostics d;
        const ut::gnss::NavData nav = ut::gnss::parse_rinex_nav_text(text, &d);
        ut::gnss::EphemerisStore store;
        store.add(nav);
        for (const auto &e : nav.kepler) {
            ut::gnss::SatState s;
            (void)store.satellite_state(e.sat, e.toe.plus_seconds(100.0), &s);
        }
        for (const auto &g : nav.glonass) {
            ut::gnss::SatState s;
            (void)store.satellite_state(g.sat, g.toe.plus_seconds(100.0), &s);
        }
        (void)ut::gnss::klobuchar_delay_m(nav.klobuchar, ut::gnss::GpsTime{1900, 1000.0}, 0.9, 0.2, 1.0, 0.5);
    } catch (const std::runtime_error &) {
    }
    return 0;
}
