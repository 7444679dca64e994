#include "plot_common.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <cairo-svg.h>
#include <fontconfig/fontconfig.h>

#include "table_io.hpp"

namespace ut_report {

Rgb jet_colour(double t) {
    t = std::clamp(t, 0.0, 1.0);
    const auto ramp = [t](double centre) { return std::clamp(1.5 - std::fabs(4.0 * t - centre), 0.0, 1.0); };
    return {ramp(3.0), ramp(2.0), ramp(1.0)};
}

std::vector<double> nice_ticks(double lo, double hi, int target) {
    std::vector<double> ticks;
    if (!(hi > lo) || target < 1) return ticks;
    const double raw = (hi - lo) / target;
    const double mag = std::pow(10.0, std::floor(std::log10(raw)));
    double step = mag;
    for (const double m : {1.0, 2.0, 2.5, 5.0, 10.0}) {
        step = m * mag;
        if (step >= raw) break;
    }
    const double first = std::ceil(lo / step - 1e-9) * step;
    for (double v = first; v <= hi + step * 1e-9; v += step)
        ticks.push_back(std::fabs(v) < step * 1e-9 ? 0.0 : v);
    return ticks;
}

double nice_ceiling(double value) {
    if (!(value > 0.0)) return 1.0;
    const double mag = std::pow(10.0, std::floor(std::log10(value)));
    for (const double m : {1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0}) {
        if (m * mag >= value * (1.0 - 1e-12)) return m * mag;
    }
    return 10.0 * mag;
}

namespace {
void set_font(cairo_t *cr, double size_px, bool bold) {
    cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL,
                           bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr, size_px);
}
}  // namespace

double text_width(cairo_t *cr, const std::string &text, double size_px, bool bold) {
    set_font(cr, size_px, bold);
    cairo_text_extents_t ext;
    cairo_text_extents(cr, text.c_str(), &ext);
    return ext.x_advance;
}

double draw_text(cairo_t *cr, const std::string &text, double x, double y, double size_px, HAlign h, VAlign v,
                 bool bold) {
    set_font(cr, size_px, bold);
    cairo_text_extents_t ext;
    cairo_text_extents(cr, text.c_str(), &ext);
    cairo_font_extents_t fext;
    cairo_font_extents(cr, &fext);
    double x0 = x;
    if (h == HAlign::kCenter) x0 = x - ext.x_advance / 2.0;
    if (h == HAlign::kRight) x0 = x - ext.x_advance;
    // Vertical placement from the font's ascent so lines of different text align.
    double y0 = y;
    if (v == VAlign::kTop) y0 = y + fext.ascent;
    if (v == VAlign::kMiddle) y0 = y + (fext.ascent - fext.descent) / 2.0;
    if (v == VAlign::kBottom) y0 = y - fext.descent;
    cairo_move_to(cr, x0, y0);
    cairo_show_text(cr, text.c_str());
    cairo_new_path(cr);
    return ext.x_advance;
}

void draw_text_on_box(cairo_t *cr, const std::string &text, double x, double y, double size_px, HAlign h,
                      VAlign v, bool bold) {
    set_font(cr, size_px, bold);
    cairo_font_extents_t fext;
    cairo_font_extents(cr, &fext);
    const double w = text_width(cr, text, size_px, bold);
    double x0 = x;
    if (h == HAlign::kCenter) x0 = x - w / 2.0;
    if (h == HAlign::kRight) x0 = x - w;
    double top = y;
    if (v == VAlign::kMiddle) top = y - (fext.ascent + fext.descent) / 2.0;
    if (v == VAlign::kBottom) top = y - fext.ascent - fext.descent;
    double r, g, b, a;
    cairo_pattern_t *source = cairo_get_source(cr);
    const bool solid = cairo_pattern_get_rgba(source, &r, &g, &b, &a) == CAIRO_STATUS_SUCCESS;
    cairo_set_source_rgba(cr, 1, 1, 1, 0.8);
    cairo_rectangle(cr, x0 - 2, top - 1, w + 4, fext.ascent + fext.descent + 2);
    cairo_fill(cr);
    if (solid)
        cairo_set_source_rgba(cr, r, g, b, a);
    else
        cairo_set_source_rgb(cr, 0, 0, 0);
    draw_text(cr, text, x, y, size_px, h, v, bold);
}

void draw_text_vertical(cairo_t *cr, const std::string &text, double x, double y, double size_px) {
    cairo_save(cr);
    cairo_translate(cr, x, y);
    cairo_rotate(cr, -M_PI / 2.0);
    draw_text(cr, text, 0.0, 0.0, size_px, HAlign::kCenter, VAlign::kMiddle);
    cairo_restore(cr);
}

void write_png_and_svg(const std::string &png_path, const std::string &svg_path, int width_px, int height_px,
                       const std::function<void(cairo_t *)> &draw) {
    {
        // Before the surface exists: a refused path throws, and nothing is left to free.
        const std::string temp = temp_path_beside(png_path);
        cairo_surface_t *surface = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, width_px, height_px);
        cairo_t *cr = cairo_create(surface);
        draw(cr);
        const cairo_status_t draw_status = cairo_status(cr);
        cairo_destroy(cr);
        const cairo_status_t write_status = draw_status == CAIRO_STATUS_SUCCESS
                                                ? cairo_surface_write_to_png(surface, temp.c_str())
                                                : draw_status;
        cairo_surface_destroy(surface);
        if (write_status != CAIRO_STATUS_SUCCESS) {
            std::remove(temp.c_str());
            throw std::runtime_error("cannot write " + png_path + ": " +
                                     cairo_status_to_string(write_status));
        }
        commit_temp_file(temp, png_path);
    }
    {
        const std::string temp = temp_path_beside(svg_path);
        cairo_surface_t *surface = cairo_svg_surface_create(temp.c_str(), width_px, height_px);
        // Pixels, not Cairo's default points, so the SVG opens at the PNG's size.
        cairo_svg_surface_set_document_unit(surface, CAIRO_SVG_UNIT_PX);
        cairo_t *cr = cairo_create(surface);
        draw(cr);
        cairo_status_t status = cairo_status(cr);
        cairo_destroy(cr);
        cairo_surface_finish(surface);
        if (status == CAIRO_STATUS_SUCCESS) status = cairo_surface_status(surface);
        cairo_surface_destroy(surface);
        if (status != CAIRO_STATUS_SUCCESS) {
            std::remove(temp.c_str());
            throw std::runtime_error("cannot write " + svg_path + ": " + cairo_status_to_string(status));
        }
        commit_temp_file(temp, svg_path);
    }
}

void release_font_caches() {
    cairo_debug_reset_static_data();
    FcFini();
}

std::string tick_label(double value) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", std::fabs(value) < 1e-12 ? 0.0 : value);
    return buf;
}

}  // namespace ut_report
