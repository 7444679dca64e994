// RINEX navigation files: 2.x GPS (.n), 2.x GLONASS (.g), 3.x mixed (GPS, GLONASS,
// Galileo, BeiDou, QZSS; SBAS/IRNSS records are skipped with a counted warning).
// Records are stored as broadcast, converted to SI units and to GPST; the orbit
// computation is in ephemeris.hpp.
//
// Example:
//     ut::gnss::Diagnostics diag;
//     ut::gnss::NavData nav = ut::gnss::read_rinex_nav("brdc1580.16n", &diag);
//     ut::gnss::EphemerisStore store;
//     store.add(nav);
#pragma once

#include <array>
#include <istream>
#include <string>
#include <vector>

#include "ut/gnss/types.hpp"

namespace ut::gnss {

// Klobuchar coefficients as broadcast (alpha in s, s/semicircle, ...; beta in s, ...).
struct KlobucharParams {
    std::array<double, 4> alpha{0, 0, 0, 0};
    std::array<double, 4> beta{0, 0, 0, 0};
    bool valid = false;
};

// GPS/QZSS LNAV, Galileo I/NAV or F/NAV, BeiDou D1/D2: all Keplerian with harmonic
// corrections. Angles in radians (RINEX gives radians already), times in GPST.
struct KeplerEphemeris {
    SatId sat;
    GpsTime toc;           // clock reference time (GPST)
    GpsTime toe;           // ephemeris reference time (GPST; BeiDou converted from BDT)
    double toe_sow = 0.0;  // toe in seconds of the system's own week (BDT for BeiDou), as broadcast
    double af0_s = 0.0, af1_s_s = 0.0, af2_s_s2 = 0.0;
    double sqrt_a_sqrt_m = 0.0, e = 0.0, i0_rad = 0.0, omega0_rad = 0.0, omega_rad = 0.0, m0_rad = 0.0;
    double delta_n_rad_s = 0.0, idot_rad_s = 0.0, omega_dot_rad_s = 0.0;
    double cuc_rad = 0.0, cus_rad = 0.0, crc_m = 0.0, crs_m = 0.0, cic_rad = 0.0, cis_rad = 0.0;
    // GPS/QZSS: TGD; Galileo: BGD E5a/E1, BGD E5b/E1; BeiDou: TGD1 (B1/B3), TGD2 (B2/B3).
    std::array<double, 2> group_delay_s{0.0, 0.0};
    int iode = 0;          // GPS IODE, Galileo IODnav, BeiDou AODE
    int iodc = 0;          // GPS IODC, BeiDou AODC
    int health = 0;        // as broadcast (GPS SV health, Galileo health bits, BeiDou SatH1)
    int data_sources = 0;  // Galileo only: bit 0/2 I/NAV, bit 1 F/NAV, bit 8 E5a clock, bit 9 E5b clock
    double fit_interval_h = 0.0;  // GPS/QZSS fit interval; 0 when not given
    double accuracy_m = 0.0;      // URA / SISA as broadcast, metres
    std::size_t line = 0;         // first line of the record in its file
};

// GLONASS FDMA: state vector at tb in PZ-90 (taken as WGS84), luni-solar acceleration.
struct GlonassEphemeris {
    SatId sat;
    GpsTime toe;                // tb converted from UTC to GPST
    double clock_bias_s = 0.0;  // -TauN as broadcast
    double gamma_n = 0.0;       // relative frequency bias GammaN
    std::array<double, 3> pos_m{0, 0, 0};
    std::array<double, 3> vel_m_s{0, 0, 0};
    std::array<double, 3> acc_m_s2{0, 0, 0};  // luni-solar acceleration term
    int health = 0;                           // Bn (0 healthy)
    int frequency_channel = 0;                // k, -7..6
    double age_days = 0.0;                    // E
    std::size_t line = 0;
};

struct NavData {
    double version = 0.0;
    KlobucharParams klobuchar;  // ION ALPHA/BETA (2.x) or IONOSPHERIC CORR GPSA/GPSB (3.x)
    int leap_seconds = -1;      // LEAP SECONDS, -1 absent
    std::vector<KeplerEphemeris> kepler;
    std::vector<GlonassEphemeris> glonass;
    std::size_t skipped_records = 0;
};

// Reads a whole file. Throws std::runtime_error only when the file cannot be opened or
// is not a RINEX navigation file; bad records are skipped with counted warnings.
// The file type comes from the header: 2.x 'N' GPS, 'G' GLONASS, 3.x 'N' with a system.
NavData read_rinex_nav(const std::string &path, Diagnostics *diag = nullptr);
NavData parse_rinex_nav(std::istream &in, Diagnostics *diag = nullptr);
NavData parse_rinex_nav_text(const std::string &text, Diagnostics *diag = nullptr);

}  // namespace ut::gnss
