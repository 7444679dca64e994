// Broadcast orbits and clocks.
//
// Frames and times (the contract the replay and the simulator rely on):
//  - satellite_state(sat, t) gives the satellite at GPST t (the TRANSMISSION time) in
//    the Earth-fixed frame OF THAT SAME INSTANT t (WGS84 ECEF; PZ-90 is taken as WGS84).
//    It does NOT rotate the position into the frame of the reception time: whoever
//    forms ranges applies the Earth rotation during the signal flight (Sagnac) once,
//    e.g. with rotate_to_reception_frame() below or inside the SDK solver (ut.h).
//  - clock_bias_s includes the relativistic correction (for Kepler orbits) and excludes
//    the group delay; a single-frequency user on the system's reference signal
//    (GPS/QZSS L1 C/A, Galileo E1 with I/NAV, BeiDou B1I, GLONASS L1) corrects the
//    pseudorange as  P + c * (clock_bias_s - group_delay_s).
//
// Example:
//     ut::gnss::SatState s;
//     if (store.satellite_state(sat, t_transmit, &s) == ut::gnss::EphemerisStatus::Ok)
//         range_m = pseudorange_m + ut::kSpeedOfLight_m_s * (s.clock_bias_s - s.group_delay_s);
#pragma once

#include <Eigen/Core>
#include <map>
#include <vector>

#include "ut/gnss/rinex_nav.hpp"
#include "ut/gnss/types.hpp"

namespace ut::gnss {

// Why no satellite state could be given. Ordered from "closest to usable" down.
enum class EphemerisStatus {
    Ok = 0,
    Unhealthy,  // an ephemeris is within its validity window, but every such one is flagged unhealthy
    OutsideFitInterval,  // ephemerides exist for this satellite, none within its validity window at t
    NoEphemeris,         // no ephemeris at all for this satellite
    UnsupportedSystem,   // SBAS, IRNSS: no orbit model here
    NotConverged,        // Kepler's equation did not converge (corrupt record)
};
const char *ephemeris_status_str(EphemerisStatus s);

struct SatState {
    Eigen::Vector3d pos_ecef_m = Eigen::Vector3d::Zero();    // at t, in the ECEF frame of t
    Eigen::Vector3d vel_ecef_m_s = Eigen::Vector3d::Zero();  // in the rotating frame
    double clock_bias_s = 0.0;  // satellite clock offset at t incl. relativistic term, excl. group delay
    double clock_drift_s_s = 0.0;
    double relativistic_s = 0.0;  // the relativistic part included in clock_bias_s
    double group_delay_s = 0.0;   // TGD / BGD(E5b,E1) / TGD1 for the reference signal; 0 for GLONASS
    int iode = 0;
    int glonass_channel = 0;  // frequency channel k (GLONASS only)
    double toe_age_s = 0.0;   // t - toe of the ephemeris used
};

// Validity windows |t - toe| used for the selection (seconds): GPS/QZSS half the
// fit interval (2 h when not given), Galileo 3 h, BeiDou 6 h, GLONASS 30 min (RTKLIB
// 2.4.3 b34 values, so that both tools choose the same records).
double validity_half_window_s(const KeplerEphemeris &eph);
inline constexpr double kGlonassValidity_s = 1800.0;

// Orbit and clock from one record (no selection, no health check).
EphemerisStatus kepler_state(const KeplerEphemeris &eph, const GpsTime &t, SatState *out);
EphemerisStatus glonass_state(const GlonassEphemeris &eph, const GpsTime &t, SatState *out);

// All records of one or more navigation files, and the choice of record per epoch:
// among the healthy records whose validity window contains t, the one with the
// smallest |t - toe| (ties: the later one). Galileo prefers I/NAV records (the E1
// single-frequency clock) and falls back to F/NAV. Thread-safe for concurrent const use.
class EphemerisStore {
  public:
    void add(const NavData &nav);  // also keeps the first valid Klobuchar set seen
    void add(const KeplerEphemeris &eph);
    void add(const GlonassEphemeris &eph);

    // Fills *out (only on Ok). The chosen record is returned through kepler/glonass when non-NULL.
    EphemerisStatus satellite_state(const SatId &sat, const GpsTime &t, SatState *out) const;
    EphemerisStatus select(const SatId &sat, const GpsTime &t, const KeplerEphemeris **kepler,
                           const GlonassEphemeris **glonass) const;

    const KlobucharParams &klobuchar() const { return klobuchar_; }
    // GLONASS frequency channel k from the navigation records, if any record has the slot.
    bool glonass_channel(int slot, int *k) const;
    std::size_t size() const;
    std::vector<SatId> satellites() const;

  private:
    std::map<SatId, std::vector<KeplerEphemeris>> kepler_;
    std::map<SatId, std::vector<GlonassEphemeris>> glonass_;
    KlobucharParams klobuchar_;
};

// Rotates a position given in the ECEF frame of the transmission time into the ECEF
// frame of the reception time, flight_time_s later (Earth rotation, "Sagnac").
Eigen::Vector3d rotate_to_reception_frame(const Eigen::Vector3d &pos_ecef_m, double flight_time_s);

// Transmission time and satellite state for a pseudorange received at t_rx:
// t_tx = t_rx - P/c - dt_sv, iterated twice for the clock. The state is at t_tx in the
// ECEF frame of t_tx (not rotated); flight_time_s = t_rx - t_tx.
EphemerisStatus state_at_transmission(const EphemerisStore &store, const SatId &sat, const GpsTime &t_rx,
                                      double pseudorange_m, SatState *out, double *flight_time_s);

// Carrier frequency of the system's reference signal (L1/E1/B1I/G1 with channel k), Hz.
double reference_frequency_hz(System system, int glonass_channel = 0);

}  // namespace ut::gnss
