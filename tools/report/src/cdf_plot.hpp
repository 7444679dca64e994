// Empirical CDF of the position error of several series on one plot (PNG + SVG).
#pragma once

#include <string>
#include <vector>

namespace ut_report {

struct CdfSeries {
    std::string name;
    std::vector<double> values_m;  // non-finite values are ignored
};

struct CdfOptions {
    std::string title = "Error CDF";
    std::string x_label = "Horizontal position error";  // " [m]" is appended
    std::string credit;
    double x_max_m = 0.0;  // <= 0: automatic (1.2 x the largest 95th percentile, rounded up)
    int width_px = 900;
    int height_px = 600;
};

struct CdfResult {
    double x_max_m = 0.0;
    std::vector<long long> beyond_axis;  // per series: values past x_max (the curve leaves the plot)
};

// Writes png_path and svg_path atomically; throws std::runtime_error on failure.
CdfResult write_cdf_plot(const std::vector<CdfSeries> &series, const CdfOptions &options,
                         const std::string &png_path, const std::string &svg_path);

}  // namespace ut_report
