// RINEX observation files, versions 2.10/2.11 and 3.00-3.05, reduced to one signal
// per satellite (the first available code in a per-system priority list, L1/E1/B1
// band by default): pseudorange, carrier phase, Doppler, C/N0 of that signal.
//
// Example:
//     ut::gnss::Diagnostics diag;
//     ut::gnss::ObsFile obs = ut::gnss::read_rinex_obs("drive.obs", {}, &diag);
//     for (const auto &epoch : obs.epochs)
//         for (const auto &s : epoch.sats) use(epoch.time, s.sat, s.pseudorange_m, s.cn0_dbhz);
#pragma once

#include <array>
#include <istream>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "ut/gnss/types.hpp"

namespace ut::gnss {

// Which observation codes to use, per system, best first. Codes are RINEX 3 style
// ("C1C"); RINEX 2 types are mapped on input: C1 -> C1C, P1 -> C1W (GPS) / C1P
// (GLONASS), C2 -> C2C, P2 -> C2W/C2P, C5 -> C5X, and L/D/S likewise.
struct ObsCodePriority {
    std::map<System, std::vector<std::string>> pseudorange_codes;

    // GPS C1C C1W C1P C1X C1L C1S; GLONASS C1C C1P; Galileo C1C C1X C1B;
    // BeiDou C2I C1I (RINEX 3.02 wrote B1I as C1I) C2X; QZSS C1C C1X C1L; SBAS C1C; IRNSS C5A.
    static ObsCodePriority defaults();
};

struct ObsReadOptions {
    ObsCodePriority priority = ObsCodePriority::defaults();
    // Epochs with flag 1 (power failure before this epoch) are kept; flags 2-5 carry
    // header/event records and no observations; flag 6 (cycle-slip records) is skipped.
    bool keep_power_failure_epochs = true;
};

// One satellite at one epoch, for the chosen signal. Missing values are NaN.
struct SatObservation {
    SatId sat;
    std::array<char, 4> code{};  // the pseudorange code used, e.g. "C1C" (NUL-terminated)
    double pseudorange_m = 0.0;  // always finite: satellites without it are dropped
    double carrier_phase_cycles =
        std::numeric_limits<double>::quiet_NaN();  // L of the same band+attribute (else same band), NaN if
                                                   // absent
    double doppler_hz = std::numeric_limits<double>::quiet_NaN();  // D likewise, NaN if absent
    double cn0_dbhz =
        std::numeric_limits<double>::quiet_NaN();  // S likewise (RINEX 2 S1 read as dB-Hz), NaN if absent
    int lli = 0;                                   // loss-of-lock indicator of the phase (0 when blank)
    int glonass_channel = 0;  // k in -7..6 from GLONASS SLOT / FRQ #; 0 unknown (-> use nav)
    bool has_glonass_channel = false;
};

struct ObsEpoch {
    GpsTime time;  // receiver time tag converted to GPST
    int flag = 0;  // 0 OK, 1 power failure before it
    double receiver_clock_offset_s =
        std::numeric_limits<double>::quiet_NaN();  // NaN when the file gives none
    std::size_t line = 0;                          // line of the epoch record, for messages
    std::vector<SatObservation> sats;              // sorted by SatId, one entry per satellite
};

struct ObsHeader {
    double version = 0.0;             // 2.11, 3.03, ...
    char file_system = 'G';           // 'G', 'R', ..., 'M' mixed
    // From TIME OF FIRST OBS ("GPS", "GLO" = UTC, "GAL", "BDT"); when blank, the time of a
    // single-system file's system (GLO for a GLONASS file), else GPS.
    std::string time_system = "GPS";
    std::array<double, 3> approx_position_ecef_m{0.0, 0.0, 0.0};
    double interval_s = 0.0;  // 0 when absent
    std::string marker_name;
    std::string receiver_type;
    // RINEX 3 types per system; RINEX 2 types are listed for every system under their
    // mapped RINEX 3 codes.
    std::map<System, std::vector<std::string>> obs_types;
    std::map<int, int> glonass_channels;  // slot -> frequency channel k
    int leap_seconds = -1;                // from LEAP SECONDS, -1 absent
};

struct ObsFile {
    ObsHeader header;
    std::vector<ObsEpoch> epochs;  // in file order
    std::size_t skipped_epochs = 0;
    std::size_t skipped_satellites = 0;  // satellite records dropped (malformed, unknown system, no code)
};

// Reads a whole file. Throws std::runtime_error only when the file cannot be opened or
// is not a RINEX observation file at all (no RINEX VERSION / TYPE line of type 'O');
// every bad line inside it is skipped with a counted warning in diag (may be NULL).
ObsFile read_rinex_obs(const std::string &path, const ObsReadOptions &options = {},
                       Diagnostics *diag = nullptr);
// Same on a stream or an in-memory buffer (used by tests and the fuzzer).
ObsFile parse_rinex_obs(std::istream &in, const ObsReadOptions &options = {}, Diagnostics *diag = nullptr);
ObsFile parse_rinex_obs_text(const std::string &text, const ObsReadOptions &options = {},
                             Diagnostics *diag = nullptr);

}  // namespace ut::gnss
