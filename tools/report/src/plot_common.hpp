// Drawing helpers shared by the Stanford diagram and the CDF plot: one drawing routine is
// replayed on a PNG and an SVG surface so both files show exactly the same figure.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <cairo.h>

namespace ut_report {

struct Rgb {
    double r, g, b;
};

// The "jet" colour map of the gLAB / WAAS Stanford plots: dark blue (t = 0) through
// cyan, yellow to dark red (t = 1). t is clamped to [0, 1].
Rgb jet_colour(double t);

// Tick positions for an axis from lo to hi with a 1-2-5 step giving about `target` ticks.
std::vector<double> nice_ticks(double lo, double hi, int target);
// A "nice" number >= value (1, 2, 2.5, 5 times a power of ten), for automatic axis ends.
double nice_ceiling(double value);

enum class HAlign { kLeft, kCenter, kRight };
enum class VAlign { kTop, kMiddle, kBottom };

// Text with the toy font API (DejaVu Sans is the Debian default; Cairo falls back to any
// sans face). Returns the drawn width in user units.
double draw_text(cairo_t *cr, const std::string &text, double x, double y, double size_px, HAlign h, VAlign v,
                 bool bold = false);
// The same on a translucent white box: small labels that sit on top of data bins.
void draw_text_on_box(cairo_t *cr, const std::string &text, double x, double y, double size_px, HAlign h,
                      VAlign v, bool bold = false);
double text_width(cairo_t *cr, const std::string &text, double size_px, bool bold = false);
// Text turned 90 degrees counter-clockwise, centred on (x, y): the y-axis label.
void draw_text_vertical(cairo_t *cr, const std::string &text, double x, double y, double size_px);

// Renders `draw` on a width x height PNG and on an SVG of the same size, each written
// atomically to `png_path` / `svg_path`. Throws std::runtime_error naming the file.
void write_png_and_svg(const std::string &png_path, const std::string &svg_path, int width_px, int height_px,
                       const std::function<void(cairo_t *)> &draw);

// Frees Cairo's and Fontconfig's process-wide font caches. Call once at the end of a
// program, after every Cairo object is destroyed; no drawing is possible afterwards.
void release_font_caches();

// "12.5" for 12.5, "60" for 60.0: tick labels without trailing zeros.
std::string tick_label(double value);

}  // namespace ut_report
