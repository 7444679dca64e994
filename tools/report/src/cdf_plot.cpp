#include "cdf_plot.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <cairo.h>

#include "plot_common.hpp"
#include "table_io.hpp"

namespace ut_report {

namespace {

// Colour-blind-safe qualitative palette (Okabe & Ito), so modes stay apart in print too.
const Rgb kPalette[] = {{0.00, 0.45, 0.70}, {0.84, 0.37, 0.00}, {0.00, 0.62, 0.45}, {0.80, 0.47, 0.65},
                        {0.90, 0.62, 0.00}, {0.34, 0.71, 0.91}, {0.35, 0.35, 0.35}, {0.94, 0.89, 0.26}};

const double kDashes[][2] = {{1.0, 0.0}, {7.0, 3.0}, {2.0, 2.5}, {9.0, 3.0}};

}  // namespace

CdfResult write_cdf_plot(const std::vector<CdfSeries> &series, const CdfOptions &opt,
                         const std::string &png_path, const std::string &svg_path) {
    if (opt.width_px < 200 || opt.height_px < 150 || opt.width_px > 10000 || opt.height_px > 10000)
        throw std::runtime_error("image size out of range");
    std::vector<std::vector<double>> sorted;
    double x_max = opt.x_max_m;
    double auto_max = 0.0;
    for (const CdfSeries &s : series) {
        std::vector<double> v;
        for (const double x : s.values_m)
            if (std::isfinite(x)) v.push_back(x);
        std::sort(v.begin(), v.end());
        // 1.2 x the 95th percentile: urban tails run to hundreds of metres and would squeeze
        // the part of the curves that tells the modes apart into the left edge.
        if (!v.empty()) auto_max = std::max(auto_max, 1.2 * percentile(v, 95.0));
        sorted.push_back(std::move(v));
    }
    if (!(x_max > 0.0)) x_max = nice_ceiling(std::max(auto_max, 1.0));
    CdfResult result;
    result.x_max_m = x_max;
    for (const auto &v : sorted)
        result.beyond_axis.push_back(
            static_cast<long long>(v.end() - std::upper_bound(v.begin(), v.end(), x_max)));

    const auto draw = [&](cairo_t *cr) {
        const double w = opt.width_px, h = opt.height_px;
        cairo_set_source_rgb(cr, 1, 1, 1);
        cairo_paint(cr);
        const double left = 72, right = 28, top = 52, bottom = opt.credit.empty() ? 62 : 80;
        const double pw = w - left - right, ph = h - top - bottom;
        // Not clamped: the clip rectangle cuts curves that run past the axis end.
        const auto px = [&](double x) { return left + x / x_max * pw; };
        const auto py = [&](double p) { return top + (1.0 - p) * ph; };

        cairo_set_source_rgb(cr, 0, 0, 0);
        draw_text(cr, opt.title, w / 2.0, 14, 18, HAlign::kCenter, VAlign::kTop, true);

        const std::vector<double> xt = nice_ticks(0.0, x_max, 8);
        const std::vector<double> yt = {0.0, 0.2, 0.4, 0.6, 0.8, 1.0};
        cairo_set_line_width(cr, 0.6);
        cairo_set_source_rgb(cr, 0.87, 0.87, 0.87);
        for (const double t : xt) {
            cairo_move_to(cr, px(t), top);
            cairo_line_to(cr, px(t), top + ph);
        }
        for (const double t : yt) {
            cairo_move_to(cr, left, py(t));
            cairo_line_to(cr, left + pw, py(t));
        }
        cairo_stroke(cr);
        // The percentiles the report quotes, so the table and the figure can be read together;
        // labelled on the left, where the curves have not risen that far yet.
        cairo_set_source_rgb(cr, 0.55, 0.55, 0.55);
        const double dash[] = {4.0, 3.0};
        cairo_set_dash(cr, dash, 2, 0.0);
        for (const double p : {0.5, 0.68, 0.95}) {
            cairo_move_to(cr, left, py(p));
            cairo_line_to(cr, left + pw, py(p));
            cairo_stroke(cr);
            draw_text_on_box(cr, tick_label(p * 100.0) + "%", left + 4, py(p) - 2, 10, HAlign::kLeft,
                             VAlign::kBottom);
        }
        cairo_set_dash(cr, nullptr, 0, 0.0);

        // Empirical CDF as a step curve: P(error <= x) jumps by 1/n at each sorted value.
        cairo_save(cr);
        cairo_rectangle(cr, left, top, pw, ph);
        cairo_clip(cr);
        for (std::size_t i = 0; i < sorted.size(); ++i) {
            const auto &v = sorted[i];
            if (v.empty()) continue;
            const Rgb c = kPalette[i % (sizeof kPalette / sizeof kPalette[0])];
            const double *d = kDashes[(i / (sizeof kPalette / sizeof kPalette[0]) + i) % 4];
            cairo_set_source_rgb(cr, c.r, c.g, c.b);
            cairo_set_line_width(cr, 2.2);
            if (d[1] > 0.0) cairo_set_dash(cr, d, 2, 0.0);
            const double n = static_cast<double>(v.size());
            cairo_move_to(cr, px(0.0), py(0.0));
            for (std::size_t k = 0; k < v.size(); ++k) {
                cairo_line_to(cr, px(v[k]), py(static_cast<double>(k) / n));
                cairo_line_to(cr, px(v[k]), py(static_cast<double>(k + 1) / n));
            }
            if (v.back() <= x_max) cairo_line_to(cr, px(x_max) + 2, py(1.0));
            cairo_stroke(cr);
            cairo_set_dash(cr, nullptr, 0, 0.0);
        }
        cairo_restore(cr);

        cairo_set_source_rgb(cr, 0, 0, 0);
        cairo_set_line_width(cr, 1.2);
        cairo_rectangle(cr, left, top, pw, ph);
        cairo_stroke(cr);
        cairo_set_line_width(cr, 1.0);
        for (const double t : xt) {
            cairo_move_to(cr, px(t), top + ph);
            cairo_line_to(cr, px(t), top + ph + 5);
            cairo_stroke(cr);
            draw_text(cr, tick_label(t), px(t), top + ph + 8, 12, HAlign::kCenter, VAlign::kTop);
        }
        for (const double t : yt) {
            cairo_move_to(cr, left, py(t));
            cairo_line_to(cr, left - 5, py(t));
            cairo_stroke(cr);
            draw_text(cr, tick_label(t), left - 8, py(t), 12, HAlign::kRight, VAlign::kMiddle);
        }
        draw_text(cr, opt.x_label + " [m]", left + pw / 2.0, top + ph + 28, 14, HAlign::kCenter,
                  VAlign::kTop);
        draw_text_vertical(cr, "Share of epochs  P(error \xE2\x89\xA4 x)", left - 48, top + ph / 2.0, 14);

        // Legend in the lower right, where CDF curves have usually already risen.
        const double line_h = 20, legend_pad = 8;
        double legend_w = 0;
        std::vector<std::string> labels;
        for (std::size_t i = 0; i < series.size(); ++i) {
            std::string label = series[i].name + "  (n=" + std::to_string(sorted[i].size());
            if (!sorted[i].empty()) label += ", 95%: " + format_fixed(percentile(sorted[i], 95.0), 1) + " m";
            label += ")";
            labels.push_back(label);
            legend_w = std::max(legend_w, text_width(cr, label, 12));
        }
        legend_w += 48 + 2 * legend_pad;
        const double legend_h = line_h * static_cast<double>(series.size()) + 2 * legend_pad;
        const double lx = left + pw - legend_w - 10, ly = top + ph - legend_h - 10;
        cairo_set_source_rgba(cr, 1, 1, 1, 0.92);
        cairo_rectangle(cr, lx, ly, legend_w, legend_h);
        cairo_fill_preserve(cr);
        cairo_set_source_rgb(cr, 0.4, 0.4, 0.4);
        cairo_set_line_width(cr, 0.8);
        cairo_stroke(cr);
        for (std::size_t i = 0; i < series.size(); ++i) {
            const double y = ly + legend_pad + line_h * (static_cast<double>(i) + 0.5);
            const Rgb c = kPalette[i % (sizeof kPalette / sizeof kPalette[0])];
            const double *d = kDashes[(i / (sizeof kPalette / sizeof kPalette[0]) + i) % 4];
            cairo_set_source_rgb(cr, c.r, c.g, c.b);
            cairo_set_line_width(cr, 2.4);
            if (d[1] > 0.0) cairo_set_dash(cr, d, 2, 0.0);
            cairo_move_to(cr, lx + legend_pad, y);
            cairo_line_to(cr, lx + legend_pad + 34, y);
            cairo_stroke(cr);
            cairo_set_dash(cr, nullptr, 0, 0.0);
            cairo_set_source_rgb(cr, 0, 0, 0);
            draw_text(cr, labels[i], lx + legend_pad + 42, y, 12, HAlign::kLeft, VAlign::kMiddle);
        }
        long long total_beyond = 0;
        for (const long long b : result.beyond_axis) total_beyond += b;
        if (total_beyond > 0) {
            cairo_set_source_rgb(cr, 0.3, 0.3, 0.3);
            draw_text(cr,
                      "axis cut at " + tick_label(x_max) + " m: " + std::to_string(total_beyond) +
                          " values beyond it (curves end below 1 there)",
                      left + pw, top + ph + 48, 10.5, HAlign::kRight, VAlign::kTop);
        }
        if (!opt.credit.empty()) {
            cairo_set_source_rgb(cr, 0.35, 0.35, 0.35);
            draw_text(cr, opt.credit, 10, h - 8, 10.5, HAlign::kLeft, VAlign::kBottom);
        }
    };
    write_png_and_svg(png_path, svg_path, opt.width_px, opt.height_px, draw);
    return result;
}

}  // namespace ut_report
