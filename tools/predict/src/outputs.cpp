#include "outputs.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include <cairo.h>
#include <cpl_error.h>
#include <gdal.h>
#include <ogr_api.h>
#include <ogr_srs_api.h>

#include "plot_common.hpp"
#include "table_io.hpp"

namespace ut::predict {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRadPerDeg = kPi / 180.0;
constexpr double kEarthRadius_m = 6371008.8;

void check_ogr(OGRErr err, const std::string &what) {
    if (err != OGRERR_NONE) throw std::runtime_error(what + " failed (OGR error " + std::to_string(err) + ")");
}

OGRGeometryH line_of(const std::vector<LonLat> &pts) {
    OGRGeometryH g = OGR_G_CreateGeometry(wkbLineString);
    for (const LonLat &p : pts) OGR_G_AddPoint_2D(g, p.lon_deg, p.lat_deg);
    return g;
}

void set_real_or_null(OGRFeatureH f, int field, double v) {
    if (std::isfinite(v))
        OGR_F_SetFieldDouble(f, field, v);
    else
        OGR_F_SetFieldNull(f, field);
}

std::string fmt(double v, int decimals) {
    if (!std::isfinite(v)) return "";
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
    return buf;
}

}  // namespace

void write_geopackage(const std::string &path, const std::vector<Station> &stations, const RunResult &run,
                      const PredictConfig &cfg) {
    GDALAllRegister();
    GDALDriverH drv = GDALGetDriverByName("GPKG");
    if (!drv) throw std::runtime_error("GDAL has no GPKG driver");
    const std::string temp = ut_report::temp_path_beside(path);
    std::remove(temp.c_str());
    CPLErrorReset();
    GDALDatasetH ds = GDALCreate(drv, temp.c_str(), 0, 0, 0, GDT_Unknown, nullptr);
    if (!ds) throw std::runtime_error("cannot create " + path);
    try {
        OGRSpatialReferenceH srs = OSRNewSpatialReference(nullptr);
        OSRImportFromEPSG(srs, 4326);
        OSRSetAxisMappingStrategy(srs, OAMS_TRADITIONAL_GIS_ORDER);
        // One layer per statistic (its median and 5th/95th percentiles over the window),
        // then the availability shares, all with the same station features.
        std::vector<std::string> layers;
        for (int k = 0; k < kNumStats; ++k) layers.push_back(std::string("predict_") + stat_name(k));
        layers.push_back("predict_availability");
        for (std::size_t li = 0; li < layers.size(); ++li) {
            OGRLayerH layer = GDALDatasetCreateLayer(ds, layers[li].c_str(), srs, wkbLineString, nullptr);
            if (!layer) throw std::runtime_error("cannot create layer " + layers[li] + " in " + path);
            const char *ints[] = {"arc_id", "station"};
            for (const char *name : ints) {
                OGRFieldDefnH fd = OGR_Fld_Create(name, OFTInteger64);
                check_ogr(OGR_L_CreateField(layer, fd, TRUE), std::string("field ") + name);
                OGR_Fld_Destroy(fd);
            }
            std::vector<std::string> reals = {"along_m", "offset_m"};
            if (li < static_cast<std::size_t>(kNumStats)) {
                reals.insert(reals.end(), {"median", "p05", "p95"});
            } else {
                reals.insert(reals.end(), {"share_pdop_lt_" + fmt(cfg.pdop_threshold, 0),
                                           "share_utpl_h_lt_al", "share_hpl_lt_al", "alert_limit_m"});
            }
            for (const auto &name : reals) {
                OGRFieldDefnH fd = OGR_Fld_Create(name.c_str(), OFTReal);
                check_ogr(OGR_L_CreateField(layer, fd, TRUE), "field " + name);
                OGR_Fld_Destroy(fd);
            }
            check_ogr(OGR_L_StartTransaction(layer), "transaction");
            for (const Unit &u : run.units) {
                if (!u.valid) continue;
                const Station &st = stations[u.station];
                OGRFeatureH f = OGR_F_Create(OGR_L_GetLayerDefn(layer));
                OGR_F_SetFieldInteger64(f, 0, st.arc_id);
                OGR_F_SetFieldInteger64(f, 1, st.index);
                OGR_F_SetFieldDouble(f, 2, st.along_m);
                OGR_F_SetFieldDouble(f, 3, u.offset_m);
                if (li < static_cast<std::size_t>(kNumStats)) {
                    set_real_or_null(f, 4, u.summary.median[li]);
                    set_real_or_null(f, 5, u.summary.p05[li]);
                    set_real_or_null(f, 6, u.summary.p95[li]);
                } else {
                    OGR_F_SetFieldDouble(f, 4, u.summary.share_pdop_ok);
                    OGR_F_SetFieldDouble(f, 5, u.summary.share_utpl_h_ok);
                    OGR_F_SetFieldDouble(f, 6, u.summary.share_hpl_ok);
                    OGR_F_SetFieldDouble(f, 7, cfg.alert_limit_m);
                }
                OGR_F_SetGeometryDirectly(f, line_of(st.piece));
                const OGRErr err = OGR_L_CreateFeature(layer, f);
                OGR_F_Destroy(f);
                check_ogr(err, "feature of " + layers[li]);
            }
            check_ogr(OGR_L_CommitTransaction(layer), "commit of " + layers[li]);
        }
        OSRDestroySpatialReference(srs);
    } catch (...) {
        GDALClose(ds);
        std::remove(temp.c_str());
        throw;
    }
    GDALClose(ds);
    if (CPLGetLastErrorType() >= CE_Failure) {
        std::remove(temp.c_str());
        throw std::runtime_error("cannot finish " + path + ": " + CPLGetLastErrorMsg());
    }
    ut_report::commit_temp_file(temp, path);
}

void write_series_csv(const std::string &path, const Station &station, double offset_m,
                      const std::vector<SkyEpoch> &sky, const std::vector<EpochPrediction> &series) {
    std::ostringstream out;
    out << "# arc_id " << station.arc_id << " station " << station.index << " lat_deg " << fmt(station.point.lat_deg, 7)
        << " lon_deg " << fmt(station.point.lon_deg, 7) << " offset_m " << fmt(offset_m, 2) << "\n";
    out << "gps_week,tow_s,in_view,los,one_reflection,two_reflections,blocked,hdop,vdop,pdop,hpl_m,utpl_h_m\n";
    for (std::size_t e = 0; e < series.size() && e < sky.size(); ++e) {
        const EpochPrediction &p = series[e];
        out << sky[e].time.week << ',' << fmt(sky[e].time.tow_s, 1) << ',' << p.in_view << ',' << p.los << ','
            << p.one_reflection << ',' << p.two_reflections << ',' << p.blocked << ',' << fmt(p.hdop, 3) << ','
            << fmt(p.vdop, 3) << ',' << fmt(p.pdop, 3) << ',' << fmt(p.hpl_m, 2) << ',' << fmt(p.utpl_h_m, 2) << '\n';
    }
    ut_report::write_file_atomic(path, out.str());
}

bool map_value(const Unit &unit, const std::string &key, double *value) {
    if (key == "share_pdop_ok") return *value = unit.summary.share_pdop_ok, true;
    if (key == "share_utpl_h_ok") return *value = unit.summary.share_utpl_h_ok, true;
    if (key == "share_hpl_ok") return *value = unit.summary.share_hpl_ok, true;
    const auto dot = key.find('.');
    if (dot == std::string::npos) return false;
    const std::string stat = key.substr(0, dot), which = key.substr(dot + 1);
    for (int k = 0; k < kNumStats; ++k)
        if (stat == stat_name(k)) {
            if (which == "median") return *value = unit.summary.median[k], true;
            if (which == "p05") return *value = unit.summary.p05[k], true;
            if (which == "p95") return *value = unit.summary.p95[k], true;
        }
    return false;
}

void write_map(const std::string &stem, const std::vector<Station> &stations, const RunResult &run,
               const MapSpec &spec) {
    // Local metres about the centre of the stations (equirectangular: a city is a few km).
    double min_lon = 1e9, max_lon = -1e9, min_lat = 1e9, max_lat = -1e9;
    for (const Station &s : stations)
        for (const LonLat &p : s.piece) {
            min_lon = std::min(min_lon, p.lon_deg), max_lon = std::max(max_lon, p.lon_deg);
            min_lat = std::min(min_lat, p.lat_deg), max_lat = std::max(max_lat, p.lat_deg);
        }
    if (stations.empty()) throw std::runtime_error("no station to draw in " + stem + ".png");
    const double lat0 = (min_lat + max_lat) / 2.0, lon0 = (min_lon + max_lon) / 2.0;
    const double kx = kEarthRadius_m * kRadPerDeg * std::cos(lat0 * kRadPerDeg), ky = kEarthRadius_m * kRadPerDeg;
    const double span_x_m = std::max((max_lon - min_lon) * kx, 1.0), span_y_m = std::max((max_lat - min_lat) * ky, 1.0);
    const int map_w = 1200;
    const double scale = map_w / span_x_m;  // px per metre
    const int map_h = std::max(200, static_cast<int>(std::lround(span_y_m * scale)));
    const int margin = 40, legend_w = 170, top = 60, bottom = 70;
    const int width = map_w + 2 * margin + legend_w, height = map_h + top + bottom;

    // Units are station-major; the first offset of each station is drawn.
    const std::size_t n_off = std::max<std::size_t>(1, run.units.size() / stations.size());
    double vmin = 1e300, vmax = -1e300;
    std::vector<double> values(run.units.size(), std::nan(""));
    for (std::size_t i = 0; i < run.units.size(); ++i) {
        const Unit &u = run.units[i];
        if (!u.valid || i % n_off != 0) continue;
        double v = 0.0;
        if (!map_value(u, spec.key, &v)) throw std::runtime_error("unknown map statistic '" + spec.key + "'");
        values[i] = v;
        if (std::isfinite(v)) vmin = std::min(vmin, v), vmax = std::max(vmax, v);
    }
    if (!(vmax >= vmin)) vmin = 0.0, vmax = 1.0;
    if (spec.key.rfind("share_", 0) == 0) vmin = 0.0, vmax = 1.0;
    if (vmax - vmin < 1e-9) vmax = vmin + 1.0;

    auto draw = [&](cairo_t *cr) {
        cairo_set_source_rgb(cr, 1, 1, 1);
        cairo_paint(cr);
        cairo_set_source_rgb(cr, 0, 0, 0);
        ut_report::draw_text(cr, spec.title, margin, 20, 18, ut_report::HAlign::kLeft, ut_report::VAlign::kMiddle, true);
        auto to_px = [&](const LonLat &p, double *x, double *y) {
            *x = margin + ((p.lon_deg - lon0) * kx + span_x_m / 2.0) * scale;
            *y = top + (span_y_m / 2.0 - (p.lat_deg - lat0) * ky) * scale;
        };
        cairo_set_line_cap(cr, CAIRO_LINE_CAP_BUTT);
        cairo_set_line_width(cr, 3.0);
        for (std::size_t i = 0; i < run.units.size(); ++i) {
            const Unit &u = run.units[i];
            if (!u.valid || i % n_off != 0) continue;
            const double v = values[i];
            if (std::isfinite(v)) {
                const ut_report::Rgb c = ut_report::jet_colour((v - vmin) / (vmax - vmin));
                cairo_set_source_rgb(cr, c.r, c.g, c.b);
            } else {
                cairo_set_source_rgb(cr, 0.55, 0.55, 0.55);  // no solution at that quantile
            }
            const Station &st = stations[u.station];
            double x = 0, y = 0;
            to_px(st.piece.front(), &x, &y);
            cairo_move_to(cr, x, y);
            for (std::size_t k = 1; k < st.piece.size(); ++k) {
                to_px(st.piece[k], &x, &y);
                cairo_line_to(cr, x, y);
            }
            cairo_stroke(cr);
        }
        // Legend: a colour bar with ticks, and grey for "no solution".
        const double lx = margin + map_w + 30, ly = top + 10, lh = std::min(300.0, map_h - 40.0), lw = 22;
        for (int k = 0; k < 100; ++k) {
            const ut_report::Rgb c = ut_report::jet_colour(1.0 - (k + 0.5) / 100.0);
            cairo_set_source_rgb(cr, c.r, c.g, c.b);
            cairo_rectangle(cr, lx, ly + lh * k / 100.0, lw, lh / 100.0 + 0.5);
            cairo_fill(cr);
        }
        cairo_set_source_rgb(cr, 0, 0, 0);
        cairo_set_line_width(cr, 1.0);
        cairo_rectangle(cr, lx, ly, lw, lh);
        cairo_stroke(cr);
        for (const double t : ut_report::nice_ticks(vmin, vmax, 6)) {
            if (t < vmin - 1e-9 || t > vmax + 1e-9) continue;
            const double y = ly + lh * (1.0 - (t - vmin) / (vmax - vmin));
            cairo_move_to(cr, lx + lw, y);
            cairo_line_to(cr, lx + lw + 5, y);
            cairo_stroke(cr);
            ut_report::draw_text(cr, ut_report::tick_label(t), lx + lw + 8, y, 12, ut_report::HAlign::kLeft,
                                 ut_report::VAlign::kMiddle);
        }
        cairo_set_source_rgb(cr, 0.55, 0.55, 0.55);
        cairo_rectangle(cr, lx, ly + lh + 15, lw, 10);
        cairo_fill(cr);
        cairo_set_source_rgb(cr, 0, 0, 0);
        ut_report::draw_text(cr, "no solution", lx + lw + 8, ly + lh + 20, 12, ut_report::HAlign::kLeft,
                             ut_report::VAlign::kMiddle);
        ut_report::draw_text(cr, spec.key, lx, ly + lh + 45, 12, ut_report::HAlign::kLeft, ut_report::VAlign::kMiddle,
                             true);
        // Scale bar: a round length about a fifth of the map's width.
        double bar_m = ut_report::nice_ceiling(span_x_m / 5.0);
        if (bar_m * scale > map_w / 2.0) bar_m /= 2.0;
        const double bx = margin, by = top + map_h + 25;
        cairo_set_line_width(cr, 4.0);
        cairo_move_to(cr, bx, by);
        cairo_line_to(cr, bx + bar_m * scale, by);
        cairo_stroke(cr);
        ut_report::draw_text(cr, ut_report::tick_label(bar_m) + " m", bx + bar_m * scale + 8, by, 12,
                             ut_report::HAlign::kLeft, ut_report::VAlign::kMiddle);
        // North arrow beside the scale bar: the map is north-up.
        ut_report::draw_text(cr, "N \xE2\x86\x91", bx + bar_m * scale + 80, by, 12, ut_report::HAlign::kLeft,
                             ut_report::VAlign::kMiddle, true);
        ut_report::draw_text(cr, spec.credit, width - margin, height - 18, 12, ut_report::HAlign::kRight,
                             ut_report::VAlign::kMiddle);
    };
    ut_report::write_png_and_svg(stem + ".png", stem + ".svg", width, height, draw);
}

}  // namespace ut::predict
