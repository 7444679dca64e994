// The Stanford diagram (Tossaint et al., the WAAS / gLAB integrity plot): position error
// on x, protection level on y, a log-coloured 2D histogram of epochs, the PL = PE
// diagonal, the alert-limit lines and the number of epochs in each integrity region.
#pragma once

#include <array>
#include <string>
#include <vector>

namespace ut_report {

// Integrity regions of one epoch, for an alert limit AL (all in metres, PE >= 0):
//   kNominal                PE <  PL <  AL   (PL bounds the error, system available)
//   kMisleading             PL <= PE <  AL   (MI: the bound failed, error below AL)
//   kHazardous              PE >= AL, PL < AL (HMI: failed bound and error past AL)
//   kUnavailable            PL >= AL, PE <= PL
//   kUnavailableMisleading  PL >= AL, PE >  PL (unavailable, but the bound failed too)
// Ties: PE == PL below AL counts as MI (a bound that is only equalled is not trusted);
// PL == AL is unavailable; PE == AL with PL < AL is HMI.
enum class Region { kNominal = 0, kMisleading, kHazardous, kUnavailable, kUnavailableMisleading };
constexpr int kRegionCount = 5;

Region classify_region(double error_m, double pl_m, double alert_limit_m);
// Short machine name used in CSV/JSON: nominal, mi, hmi, unavailable, unavailable_mi.
const char *region_key(Region region);
// Human label drawn in the diagram.
const char *region_label(Region region);

struct ErrorPlPair {
    double error_m;
    double pl_m;
};

struct RegionCounts {
    std::array<long long, kRegionCount> count{};
    long long total() const;
    long long of(Region r) const { return count[static_cast<int>(r)]; }
    // Fraction in [0, 1]; 0 when there are no epochs.
    double share(Region r) const;
    // Epochs whose bound failed, in any region: MI + HMI + unavailable MI.
    long long misleading_total() const;
};

RegionCounts count_regions(const std::vector<ErrorPlPair> &pairs, double alert_limit_m);

struct StanfordOptions {
    std::string title = "Stanford diagram";
    std::string error_label = "Position error";  // " [m]" is appended
    std::string pl_label = "Protection level";   // " [m]" is appended
    std::string credit;                          // printed at the bottom when not empty
    double alert_limit_m = 40.0;
    double axis_max_m = 60.0;  // <= 0: automatic (99.9th percentile of max(PE, PL), rounded up)
    double bin_m = 0.5;
    int width_px = 900;
    int height_px = 800;
    long long no_solution_epochs = 0;  // epochs without a position or PL, noted on the plot
};

// Bins per axis at most: beyond, the histogram costs more than the picture can show.
constexpr double kMaxStanfordBins = 4000.0;

struct StanfordResult {
    RegionCounts counts;
    double axis_max_m = 0.0;    // the range actually drawn
    double bin_m = 0.0;         // the bin actually used: for an automatic range that would need more
                                // than kMaxStanfordBins, widened to about 1000 bins per axis
    long long beyond_axes = 0;  // epochs drawn clamped on the edge
    long long max_bin_count = 0;
    std::vector<std::string> warnings;
};

// Output files for a stem "dir/name": name.png, name.svg, name_regions.csv, name_regions.json.
struct StanfordPaths {
    std::string png, svg, regions_csv, regions_json;
};
StanfordPaths stanford_paths(const std::string &stem);

// Draws the diagram and writes the four files atomically. Pairs with a non-finite value
// must be filtered out by the caller. Throws std::runtime_error on invalid options or an
// unwritable file.
StanfordResult write_stanford(const std::vector<ErrorPlPair> &pairs, const StanfordOptions &options,
                              const std::string &stem);

// The regions table alone, as written next to the image (used by the report too).
std::string regions_csv(const RegionCounts &counts);
std::string regions_json(const RegionCounts &counts, const StanfordOptions &options,
                         const StanfordResult &result);

}  // namespace ut_report
