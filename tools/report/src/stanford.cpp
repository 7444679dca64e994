#include "stanford.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include <cairo.h>

#include "plot_common.hpp"
#include "table_io.hpp"

namespace ut_report {

Region classify_region(double error_m, double pl_m, double alert_limit_m) {
    if (pl_m >= alert_limit_m) return error_m > pl_m ? Region::kUnavailableMisleading : Region::kUnavailable;
    if (error_m >= alert_limit_m) return Region::kHazardous;
    if (error_m >= pl_m) return Region::kMisleading;
    return Region::kNominal;
}

const char *region_key(Region region) {
    switch (region) {
        case Region::kNominal:
            return "nominal";
        case Region::kMisleading:
            return "mi";
        case Region::kHazardous:
            return "hmi";
        case Region::kUnavailable:
            return "unavailable";
        case Region::kUnavailableMisleading:
            return "unavailable_mi";
    }
    return "?";
}

const char *region_label(Region region) {
    switch (region) {
        case Region::kNominal:
            return "Normal operation";
        case Region::kMisleading:
            return "MI";
        case Region::kHazardous:
            return "HMI";
        case Region::kUnavailable:
            return "System unavailable";
        case Region::kUnavailableMisleading:
            return "Unavailable & MI";
    }
    return "?";
}

long long RegionCounts::total() const {
    long long n = 0;
    for (const long long c : count) n += c;
    return n;
}

double RegionCounts::share(Region r) const {
    const long long n = total();
    return n > 0 ? static_cast<double>(of(r)) / static_cast<double>(n) : 0.0;
}

long long RegionCounts::misleading_total() const {
    return of(Region::kMisleading) + of(Region::kHazardous) + of(Region::kUnavailableMisleading);
}

RegionCounts count_regions(const std::vector<ErrorPlPair> &pairs, double alert_limit_m) {
    RegionCounts counts;
    for (const ErrorPlPair &p : pairs)
        ++counts.count[static_cast<int>(classify_region(p.error_m, p.pl_m, alert_limit_m))];
    return counts;
}

StanfordPaths stanford_paths(const std::string &stem) {
    return {stem + ".png", stem + ".svg", stem + "_regions.csv", stem + "_regions.json"};
}

namespace {

constexpr Region kAllRegions[kRegionCount] = {Region::kNominal, Region::kMisleading, Region::kHazardous,
                                              Region::kUnavailable, Region::kUnavailableMisleading};

// Shares near zero matter most in integrity (1e-7 is the aviation budget), so small
// non-zero shares keep three significant digits instead of rounding to "0.00%".
std::string percent_text(long long count, long long total) {
    if (total <= 0) return "0%";
    const double pct = 100.0 * static_cast<double>(count) / static_cast<double>(total);
    char buf[48];
    if (count > 0 && pct < 0.01)
        std::snprintf(buf, sizeof buf, "%.3g%%", pct);
    else
        std::snprintf(buf, sizeof buf, "%.2f%%", pct);
    return buf;
}

struct Frame {
    double left, top, side;  // plot square in pixels
    double axis_max_m;
    double px(double x_m) const { return left + std::clamp(x_m, 0.0, axis_max_m) / axis_max_m * side; }
    double py(double y_m) const { return top + side - std::clamp(y_m, 0.0, axis_max_m) / axis_max_m * side; }
};

struct Histogram {
    int bins = 0;
    std::vector<long long> cells;  // [y * bins + x]
    long long max_count = 0;
    long long beyond = 0;
};

Histogram bin_pairs(const std::vector<ErrorPlPair> &pairs, double axis_max_m, double bin_m) {
    Histogram h;
    h.bins = std::max(1, static_cast<int>(std::ceil(axis_max_m / bin_m - 1e-9)));
    h.cells.assign(static_cast<std::size_t>(h.bins) * static_cast<std::size_t>(h.bins), 0);
    const auto index = [&](double v) {
        const int i = static_cast<int>(std::floor(v / bin_m));
        return std::clamp(i, 0, h.bins - 1);
    };
    for (const ErrorPlPair &p : pairs) {
        if (p.error_m > axis_max_m || p.pl_m > axis_max_m) ++h.beyond;
        long long &cell = h.cells[static_cast<std::size_t>(index(p.pl_m)) * static_cast<std::size_t>(h.bins) +
                                  static_cast<std::size_t>(index(p.error_m))];
        ++cell;
        h.max_count = std::max(h.max_count, cell);
    }
    return h;
}

// log10 colour: a bin with 1 epoch is dark blue, the fullest bin dark red.
double colour_position(long long count, long long max_count) {
    if (max_count <= 1) return 0.0;
    return std::log10(static_cast<double>(count)) / std::log10(static_cast<double>(max_count));
}

struct LabelBox {
    double x0 = 0, y0 = 0, w = 0, h = 0, size = 14;
};

LabelBox measure_label(cairo_t *cr, const std::string &name, const std::string &value, double size) {
    LabelBox box;
    box.size = size;
    box.w = std::max(text_width(cr, name, size, true), text_width(cr, value, size)) + 10.0;
    box.h = 2.0 * size * 1.25 + 6.0;
    return box;
}

// A two-line label on a translucent white box, so it stays legible over bins.
void paint_label(cairo_t *cr, const std::string &name, const std::string &value, const LabelBox &box,
                 const Rgb &colour) {
    cairo_set_source_rgba(cr, 1.0, 1.0, 1.0, 0.85);
    cairo_rectangle(cr, box.x0, box.y0, box.w, box.h);
    cairo_fill_preserve(cr);
    cairo_set_source_rgba(cr, 0.3, 0.3, 0.3, 0.9);
    cairo_set_line_width(cr, 0.8);
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, colour.r, colour.g, colour.b);
    draw_text(cr, name, box.x0 + box.w / 2.0, box.y0 + 3.0, box.size, HAlign::kCenter, VAlign::kTop, true);
    draw_text(cr, value, box.x0 + box.w / 2.0, box.y0 + 3.0 + box.size * 1.25, box.size, HAlign::kCenter,
              VAlign::kTop);
}

// Epochs per bin summed over rectangles in O(1): labels are placed where they hide least.
class SummedCounts {
  public:
    explicit SummedCounts(const Histogram &h) : n_(h.bins), sum_((h.bins + 1) * (h.bins + 1), 0) {
        for (int y = 0; y < n_; ++y)
            for (int x = 0; x < n_; ++x)
                at(x + 1, y + 1) = h.cells[static_cast<std::size_t>(y) * static_cast<std::size_t>(n_) +
                                           static_cast<std::size_t>(x)] +
                                   at(x, y + 1) + at(x + 1, y) - at(x, y);
    }
    // Epochs in bins x0..x1, y0..y1 inclusive (clamped to the grid).
    long long sum(int x0, int y0, int x1, int y1) const {
        x0 = std::clamp(x0, 0, n_ - 1), x1 = std::clamp(x1, 0, n_ - 1);
        y0 = std::clamp(y0, 0, n_ - 1), y1 = std::clamp(y1, 0, n_ - 1);
        return get(x1 + 1, y1 + 1) - get(x0, y1 + 1) - get(x1 + 1, y0) + get(x0, y0);
    }

  private:
    long long &at(int x, int y) {
        return sum_[static_cast<std::size_t>(y) * static_cast<std::size_t>(n_ + 1) +
                    static_cast<std::size_t>(x)];
    }
    long long get(int x, int y) const {
        return sum_[static_cast<std::size_t>(y) * static_cast<std::size_t>(n_ + 1) +
                    static_cast<std::size_t>(x)];
    }
    int n_;
    std::vector<long long> sum_;
};

// Where a region's label goes: the whole box inside the region (the regions are convex,
// so four corners inside suffice), hiding as few epochs as possible, then as close to
// the usual spot as possible. The font shrinks when the region is too small for it.
LabelBox place_label(cairo_t *cr, const Frame &f, const SummedCounts &counts, double bin_m, double al,
                     Region region, const std::string &name, const std::string &value, double pref_x,
                     double pref_y) {
    const auto to_m_x = [&](double px) { return (px - f.left) / f.side * f.axis_max_m; };
    const auto to_m_y = [&](double py) { return (f.top + f.side - py) / f.side * f.axis_max_m; };
    const double pad = 4.0, step = 5.0;
    for (double size = 14.0; size >= 8.0; size -= 1.0) {
        LabelBox box = measure_label(cr, name, value, size);
        bool found = false;
        long long best_cost = 0;
        double best_dist = 0.0;
        for (double y0 = f.top + pad; y0 + box.h + pad <= f.top + f.side; y0 += step) {
            for (double x0 = f.left + pad; x0 + box.w + pad <= f.left + f.side; x0 += step) {
                const double xa = to_m_x(x0 - pad), xb = to_m_x(x0 + box.w + pad);
                const double ya = to_m_y(y0 + box.h + pad), yb = to_m_y(y0 - pad);
                if (classify_region(xa, ya, al) != region || classify_region(xa, yb, al) != region ||
                    classify_region(xb, ya, al) != region || classify_region(xb, yb, al) != region)
                    continue;
                const long long cost = counts.sum(static_cast<int>(xa / bin_m), static_cast<int>(ya / bin_m),
                                                  static_cast<int>(xb / bin_m), static_cast<int>(yb / bin_m));
                const double dist = std::hypot(x0 + box.w / 2.0 - pref_x, y0 + box.h / 2.0 - pref_y);
                if (!found || cost < best_cost || (cost == best_cost && dist < best_dist)) {
                    found = true;
                    best_cost = cost;
                    best_dist = dist;
                    box.x0 = x0;
                    box.y0 = y0;
                }
            }
        }
        if (found) return box;
    }
    LabelBox box = measure_label(cr, name, value, 8.0);
    box.x0 = pref_x - box.w / 2.0;
    box.y0 = pref_y - box.h / 2.0;
    return box;
}

void draw_stanford(cairo_t *cr, const Histogram &hist, const RegionCounts &counts, const StanfordOptions &opt,
                   double axis_max_m, long long beyond) {
    const double w = opt.width_px, h = opt.height_px;
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);

    const double margin_left = 78, margin_right = 150, margin_top = 74,
                 margin_bottom = opt.credit.empty() ? 72 : 92;
    const double side =
        std::max(50.0, std::min(w - margin_left - margin_right, h - margin_top - margin_bottom));
    Frame f{margin_left + std::max(0.0, (w - margin_left - margin_right - side) / 2.0), margin_top, side,
            axis_max_m};
    const double al = opt.alert_limit_m;

    // Title and the numbers a reader needs to trust the figure.
    cairo_set_source_rgb(cr, 0, 0, 0);
    draw_text(cr, opt.title, w / 2.0, 14, 19, HAlign::kCenter, VAlign::kTop, true);
    std::ostringstream sub;
    sub << counts.total() << " epochs   AL = " << tick_label(al) << " m   bin " << tick_label(opt.bin_m)
        << " m";
    if (opt.no_solution_epochs > 0)
        sub << "   (" << opt.no_solution_epochs << " without solution, not plotted)";
    cairo_set_source_rgb(cr, 0.25, 0.25, 0.25);
    draw_text(cr, sub.str(), w / 2.0, 42, 12.5, HAlign::kCenter, VAlign::kTop);

    // Grid under the data.
    const std::vector<double> ticks = nice_ticks(0.0, axis_max_m, 8);
    cairo_set_line_width(cr, 0.6);
    cairo_set_source_rgb(cr, 0.88, 0.88, 0.88);
    for (const double t : ticks) {
        cairo_move_to(cr, f.px(t), f.top);
        cairo_line_to(cr, f.px(t), f.top + side);
        cairo_move_to(cr, f.left, f.py(t));
        cairo_line_to(cr, f.left + side, f.py(t));
    }
    cairo_stroke(cr);

    // Histogram cells, slightly overlapped so no hairline gaps show between neighbours.
    const double cell_px = side / hist.bins * (opt.bin_m * hist.bins / axis_max_m);
    for (int iy = 0; iy < hist.bins; ++iy) {
        for (int ix = 0; ix < hist.bins; ++ix) {
            const long long c =
                hist.cells[static_cast<std::size_t>(iy) * static_cast<std::size_t>(hist.bins) +
                           static_cast<std::size_t>(ix)];
            if (c == 0) continue;
            const Rgb col = jet_colour(colour_position(c, hist.max_count));
            cairo_set_source_rgb(cr, col.r, col.g, col.b);
            const double x0 = f.left + ix * cell_px;
            const double y1 = f.top + side - iy * cell_px;
            const double x1 = std::min(x0 + cell_px + 0.3, f.left + side);
            const double y0 = std::max(y1 - cell_px - 0.3, f.top);
            cairo_rectangle(cr, x0, y0, x1 - x0, y1 - y0);
            cairo_fill(cr);
        }
    }

    // Region boundaries: PL = PE, PE = AL, PL = AL.
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_set_line_width(cr, 1.6);
    cairo_move_to(cr, f.px(0), f.py(0));
    cairo_line_to(cr, f.px(axis_max_m), f.py(axis_max_m));
    cairo_move_to(cr, f.px(al), f.py(0));
    cairo_line_to(cr, f.px(al), f.py(axis_max_m));
    cairo_move_to(cr, f.px(0), f.py(al));
    cairo_line_to(cr, f.px(axis_max_m), f.py(al));
    cairo_stroke(cr);

    // Region labels, each where it hides the fewest epochs.
    const double m = axis_max_m;
    const SummedCounts summed(hist);
    const Rgb black{0, 0, 0}, dark_red{0.65, 0, 0}, dark_orange{0.6, 0.3, 0};
    const struct {
        Region region;
        double pref_x_m, pref_y_m;
        Rgb colour;
    } labels[] = {{Region::kNominal, 0.2 * al, 0.85 * al, black},
                  {Region::kMisleading, 0.65 * al, 0.1 * al, dark_orange},
                  {Region::kHazardous, (al + m) / 2.0, al / 2.0, dark_red},
                  {Region::kUnavailable, 0.3 * al, (al + m) / 2.0, black},
                  {Region::kUnavailableMisleading, (al + 2.0 * m) / 3.0, (2.0 * al + m) / 3.0, dark_orange}};
    for (const auto &l : labels) {
        const std::string value = std::to_string(counts.of(l.region)) + " (" +
                                  percent_text(counts.of(l.region), counts.total()) + ")";
        const LabelBox box = place_label(cr, f, summed, opt.bin_m, al, l.region, region_label(l.region),
                                         value, f.px(l.pref_x_m), f.py(l.pref_y_m));
        paint_label(cr, region_label(l.region), value, box, l.colour);
    }

    // Small line labels.
    cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
    draw_text_on_box(cr, "AL", f.px(al) + 4, f.top + 5, 11, HAlign::kLeft, VAlign::kTop, true);
    draw_text_on_box(cr, "AL", f.left + side - 5, f.py(al) - 4, 11, HAlign::kRight, VAlign::kBottom, true);
    {
        cairo_save(cr);
        // Halfway up the available part of the diagonal: clear of the small unavailable-MI corner.
        const double t = 0.75 * al;
        cairo_translate(cr, f.px(t), f.py(t));
        cairo_rotate(cr, -M_PI / 4.0);
        draw_text_on_box(cr, "PL = PE", -6, -5, 11, HAlign::kRight, VAlign::kBottom, true);
        cairo_restore(cr);
    }

    // Frame and ticks.
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_set_line_width(cr, 1.2);
    cairo_rectangle(cr, f.left, f.top, side, side);
    cairo_stroke(cr);
    cairo_set_line_width(cr, 1.0);
    for (const double t : ticks) {
        cairo_move_to(cr, f.px(t), f.top + side);
        cairo_line_to(cr, f.px(t), f.top + side + 5);
        cairo_move_to(cr, f.left, f.py(t));
        cairo_line_to(cr, f.left - 5, f.py(t));
        cairo_stroke(cr);
        draw_text(cr, tick_label(t), f.px(t), f.top + side + 8, 12, HAlign::kCenter, VAlign::kTop);
        draw_text(cr, tick_label(t), f.left - 8, f.py(t), 12, HAlign::kRight, VAlign::kMiddle);
    }
    draw_text(cr, opt.error_label + " [m]", f.left + side / 2.0, f.top + side + 30, 14, HAlign::kCenter,
              VAlign::kTop);
    draw_text_vertical(cr, opt.pl_label + " [m]", f.left - 50, f.top + side / 2.0, 14);
    if (beyond > 0) {
        cairo_set_source_rgb(cr, 0.3, 0.3, 0.3);
        draw_text(cr, std::to_string(beyond) + " epochs beyond the axes drawn on the edge", f.left + side,
                  f.top + side + 50, 10.5, HAlign::kRight, VAlign::kTop);
    }

    // Colour bar, log scale, with decade ticks labelled in epochs per bin.
    const double bar_x = f.left + side + 28, bar_w = 18, bar_top = f.top, bar_h = side;
    const long long max_count = std::max<long long>(1, hist.max_count);
    // One gradient rather than many rectangles: abutting anti-aliased strips show seams.
    cairo_pattern_t *gradient = cairo_pattern_create_linear(0.0, bar_top + bar_h, 0.0, bar_top);
    for (int i = 0; i <= 32; ++i) {
        const Rgb col = jet_colour(i / 32.0);
        cairo_pattern_add_color_stop_rgb(gradient, i / 32.0, col.r, col.g, col.b);
    }
    cairo_set_source(cr, gradient);
    cairo_rectangle(cr, bar_x, bar_top, bar_w, bar_h);
    cairo_fill(cr);
    cairo_pattern_destroy(gradient);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_set_line_width(cr, 1.0);
    cairo_rectangle(cr, bar_x, bar_top, bar_w, bar_h);
    cairo_stroke(cr);
    const double log_max = std::log10(static_cast<double>(max_count));
    std::vector<long long> bar_ticks;
    if (log_max < 1.0) {
        for (const long long v : {1LL, 2LL, 5LL})
            if (v <= max_count) bar_ticks.push_back(v);
        if (bar_ticks.back() != max_count) bar_ticks.push_back(max_count);
    } else {
        for (long long v = 1; v <= max_count; v *= 10) bar_ticks.push_back(v);
    }
    for (const long long v : bar_ticks) {
        const double t = log_max > 0 ? std::log10(static_cast<double>(v)) / log_max : 0.0;
        const double y = bar_top + bar_h - t * bar_h;
        cairo_move_to(cr, bar_x + bar_w, y);
        cairo_line_to(cr, bar_x + bar_w + 5, y);
        cairo_stroke(cr);
        draw_text(cr, std::to_string(v), bar_x + bar_w + 8, y, 11.5, HAlign::kLeft, VAlign::kMiddle);
    }
    if (bar_ticks.back() != max_count)
        draw_text(cr, "max " + std::to_string(max_count), bar_x + bar_w / 2.0, bar_top - 4, 10.5,
                  HAlign::kCenter, VAlign::kBottom);
    draw_text_vertical(cr, "Epochs per bin (log scale)", bar_x + bar_w + 62, bar_top + bar_h / 2.0, 13);

    if (!opt.credit.empty()) {
        cairo_set_source_rgb(cr, 0.35, 0.35, 0.35);
        draw_text(cr, opt.credit, 10, h - 8, 10.5, HAlign::kLeft, VAlign::kBottom);
    }
}

}  // namespace

std::string regions_csv(const RegionCounts &counts) {
    std::ostringstream out;
    out << "region,count,share\n";
    for (const Region r : kAllRegions)
        out << region_key(r) << ',' << counts.of(r) << ',' << format_fixed(counts.share(r), 9) << '\n';
    out << "total," << counts.total() << ',' << format_fixed(counts.total() > 0 ? 1.0 : 0.0, 9) << '\n';
    return out.str();
}

std::string regions_json(const RegionCounts &counts, const StanfordOptions &options,
                         const StanfordResult &result) {
    std::ostringstream out;
    out << "{\n  \"title\": " << json_string(options.title) << ",\n";
    out << "  \"alert_limit_m\": " << json_number(options.alert_limit_m, 3) << ",\n";
    out << "  \"axis_max_m\": " << json_number(result.axis_max_m, 3) << ",\n";
    out << "  \"bin_m\": " << json_number(options.bin_m, 3) << ",\n";
    out << "  \"epochs\": " << counts.total() << ",\n";
    out << "  \"no_solution_epochs\": " << options.no_solution_epochs << ",\n";
    out << "  \"beyond_axes\": " << result.beyond_axes << ",\n";
    out << "  \"regions\": {\n";
    for (int i = 0; i < kRegionCount; ++i) {
        const Region r = kAllRegions[i];
        out << "    " << json_string(region_key(r)) << ": {\"count\": " << counts.of(r)
            << ", \"share\": " << format_fixed(counts.share(r), 9) << "}" << (i + 1 < kRegionCount ? "," : "")
            << "\n";
    }
    out << "  }\n}\n";
    return out.str();
}

StanfordResult write_stanford(const std::vector<ErrorPlPair> &pairs, const StanfordOptions &requested,
                              const std::string &stem) {
    StanfordOptions options = requested;
    if (!(options.alert_limit_m > 0.0)) throw std::runtime_error("alert limit must be > 0 m");
    if (!(options.bin_m > 0.0)) throw std::runtime_error("bin size must be > 0 m");
    if (options.width_px < 200 || options.height_px < 200 || options.width_px > 10000 ||
        options.height_px > 10000)
        throw std::runtime_error("image size must be 200..10000 px per side");

    StanfordResult result;
    result.counts = count_regions(pairs, options.alert_limit_m);
    double axis = options.axis_max_m;
    if (!(axis > 0.0)) {
        // The 99.9th percentile, not the maximum: one wild epoch would otherwise squeeze the
        // rest into a corner. The few beyond are drawn on the edge and still counted.
        std::vector<double> larger;
        larger.reserve(pairs.size());
        for (const ErrorPlPair &p : pairs) larger.push_back(std::max(p.error_m, p.pl_m));
        const double robust_max = larger.empty() ? 0.0 : percentile(larger, 99.9);
        axis = nice_ceiling(std::max(robust_max * 1.05, 1.25 * options.alert_limit_m));
    }
    // Regions past AL must stay visible, or their counts would have nowhere to be drawn.
    if (axis < 1.2 * options.alert_limit_m) {
        const double widened = nice_ceiling(1.25 * options.alert_limit_m);
        result.warnings.push_back("axis range " + tick_label(axis) +
                                  " m does not show the regions past the AL; using " + tick_label(widened) +
                                  " m");
        axis = widened;
    }
    if (axis / options.bin_m > kMaxStanfordBins) {
        // An automatic range follows the data, so the bin follows the range; a range and a
        // bin both given are the user's to fix.
        if (requested.axis_max_m > 0.0)
            throw std::runtime_error("bin size too small for the axis range (> 4000 bins)");
        // 1000 bins: still finer than the pixels of the plot, and a quarter of the cost.
        const double wider = nice_ceiling(axis / 1000.0);
        result.warnings.push_back("automatic range " + tick_label(axis) + " m needs more than 4000 bins of " +
                                  tick_label(options.bin_m) + " m; using bins of " + tick_label(wider) + " m");
        options.bin_m = wider;
    }
    result.bin_m = options.bin_m;
    result.axis_max_m = axis;
    const Histogram hist = bin_pairs(pairs, axis, options.bin_m);
    result.beyond_axes = hist.beyond;
    result.max_bin_count = hist.max_count;

    const StanfordPaths paths = stanford_paths(stem);
    write_png_and_svg(paths.png, paths.svg, options.width_px, options.height_px, [&](cairo_t *cr) {
        draw_stanford(cr, hist, result.counts, options, axis, hist.beyond);
    });
    write_file_atomic(paths.regions_csv, regions_csv(result.counts));
    write_file_atomic(paths.regions_json, regions_json(result.counts, options, result));
    return result;
}

}  // namespace ut_report
