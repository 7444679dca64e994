// The realism check: the same figures from a simulated drive and a real one, so the
// simulator can be judged in the position domain and not only in the range domain.
//
// Range errors are measured the same way on both: pseudorange minus (geometric range at
// the truth position + satellite clock + Klobuchar + Saastamoinen), less a receiver clock
// per epoch that is the centre of the densest 10 m cluster of GPS residuals (the LOS
// signals agree with each other, reflections spread upwards), and a constant offset per
// further system over the drive (a receiver's inter-system bias).
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "ut/gnss/ephemeris.hpp"
#include "ut/gnss/rinex_obs.hpp"
#include "ut/gnss/truth.hpp"

namespace ut::sim {

// Centre (mean of the members) of the window of width_m holding the most values; among
// equally full windows the lowest. NaN for no value.
double densest_cluster_centre(std::vector<double> values, double width_m = 10.0);

struct RangeErrorSample {
    double t_s = 0.0;  // since the first observation epoch
    ut::gnss::SatId sat;
    double el_deg = 0.0;
    double cn0_dbhz = 0.0;
    double error_m = 0.0;
};

// Every satellite above elevation_mask_deg with an ephemeris and a truth position.
std::vector<RangeErrorSample> range_errors(const ut::gnss::ObsFile &obs, const ut::gnss::EphemerisStore &store,
                                           const ut::gnss::Truth &truth, const std::vector<ut::gnss::System> &systems,
                                           double elevation_mask_deg);

struct PositionRow {
    double t_s = 0.0;  // since the first observation epoch
    double err_h_m = 0.0;
};

// Rows of an epochs.csv (utrench-replay or utrench-rtkpos) of one mode, status ok, with
// a horizontal error; t relative to t0.
std::vector<PositionRow> read_position_rows(const std::string &path, const std::string &mode,
                                            const ut::gnss::GpsTime &t0);

struct RealismFigures {
    long epochs = 0;  // observation epochs in the window
    long standard_solved = 0;
    double standard_h50_m = 0, standard_h95_m = 0;
    long rtklib_solved = 0;
    double rtklib_availability = 0, rtklib_h50_m = 0, rtklib_h95_m = 0;
    long ranges = 0;
    double share_over_10 = 0, share_over_30 = 0, share_over_100 = 0;
    double over10_per_epoch_median = 0;
    struct Band {
        std::string name;
        double lo_dbhz, hi_dbhz;
        long count = 0;
        double median_abs_m = 0;
    };
    std::vector<Band> bands;
};

// Linear interpolation between order statistics (as utrench-replay's summary); NaN empty.
double percentile(std::vector<double> v, double p);

RealismFigures realism_figures(const std::vector<double> &epoch_times_s, const std::vector<RangeErrorSample> &ranges,
                               const std::vector<PositionRow> &standard, const std::vector<PositionRow> &rtklib,
                               double from_s, double to_s);

}  // namespace ut::sim
