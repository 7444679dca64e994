#include "citygen.hpp"

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "core/geodesy.hpp"
#include "output.hpp"
#include "rng.hpp"

namespace ut::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;

struct LocalToLonLat {
    Eigen::Vector3d origin;
    Eigen::Matrix3d enu_to_ecef;
    LocalToLonLat(double lat_deg, double lon_deg) {
        const ut::Geodetic g{lat_deg * kPi / 180.0, lon_deg * kPi / 180.0, 0.0};
        origin = ut::geodetic_to_ecef(g);
        enu_to_ecef = ut::ecef_to_enu_rotation(g.lat_rad, g.lon_rad).transpose();
    }
    std::string operator()(double x, double y) const {
        const ut::Geodetic g = ut::ecef_to_geodetic(origin + enu_to_ecef * Eigen::Vector3d(x, y, 0.0));
        char buf[64];
        std::snprintf(buf, sizeof buf, "[%.8f,%.8f]", g.lon_rad * 180.0 / kPi, g.lat_rad * 180.0 / kPi);
        return buf;
    }
};

std::string fmt_d(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.1f", v);
    return buf;
}

// D19.12-style field as RINEX navigation files carry them.
std::string nav_field(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%19.12E", v);
    return buf;
}

}  // namespace

std::string generate_city(const std::string &dir, const CityOptions &opt) {
    Rng rng(opt.seed * 104729u + 3u);
    const LocalToLonLat to_ll(opt.origin_lat_deg, opt.origin_lon_deg);
    // Street axes: positions of the street centrelines and their widths.
    auto make_axes = [&](int blocks, std::vector<double> *centre, std::vector<double> *width) {
        double pos = 0.0;
        for (int i = 0; i <= blocks; ++i) {
            const double w = rng.uniform(14.0, 30.0);
            width->push_back(w);
            centre->push_back(pos);
            pos += rng.uniform(70.0, 130.0) + w;
        }
    };
    std::vector<double> cx, wx, cy, wy;
    make_axes(opt.blocks_x, &cx, &wx);
    make_axes(opt.blocks_y, &cy, &wy);
    const double x_off = cx.back() / 2.0, y_off = cy.back() / 2.0;
    for (auto &v : cx) v -= x_off;
    for (auto &v : cy) v -= y_off;

    std::string b = "{\"type\":\"FeatureCollection\",\"name\":\"buildings\",\"features\":[\n";
    bool first = true;
    int buildings = 0, no_height = 0, levels_only = 0, squares = 0;
    auto polygon = [&](const std::vector<Eigen::Vector2d> &ring, double h, int mode) {
        std::string f = first ? "" : ",\n";
        first = false;
        f += "{\"type\":\"Feature\",\"properties\":{\"building\":\"yes\"";
        if (mode == 0) f += ",\"height\":" + fmt_d(h);
        if (mode == 1) f += ",\"building:levels\":" + std::to_string(std::max(1, static_cast<int>(h / 3.0)));
        f += "},\"geometry\":{\"type\":\"Polygon\",\"coordinates\":[[";
        for (size_t i = 0; i <= ring.size(); ++i)
            f += (i ? "," : "") + to_ll(ring[i % ring.size()].x(), ring[i % ring.size()].y());
        f += "]]}}";
        b += f;
        ++buildings;
    };
    for (int i = 0; i < opt.blocks_x; ++i)
        for (int j = 0; j < opt.blocks_y; ++j) {
            const double x0 = cx[i] + wx[i] / 2, x1 = cx[i + 1] - wx[i + 1] / 2;
            const double y0 = cy[j] + wy[j] / 2, y1 = cy[j + 1] - wy[j + 1] / 2;
            if (rng.uniform() < 0.08) {  // an open square: distant facades across it
                ++squares;
                continue;
            }
            const double base_h = rng.uniform(12.0, 35.0);
            const double depth = rng.uniform(12.0, 18.0);
            // Perimeter lots along each of the four sides, walking the block outline.
            const Eigen::Vector2d corners[4] = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
            for (int side = 0; side < 4; ++side) {
                const Eigen::Vector2d a = corners[side], c = corners[(side + 1) % 4];
                const double len = (c - a).norm();
                const Eigen::Vector2d u = (c - a) / len, in(-u.y(), u.x());  // block interior is left
                // Corners belong to the sides running in x so lots do not overlap.
                const double start = (side % 2 == 1) ? depth : 0.0, end = (side % 2 == 1) ? len - depth : len;
                double s = start;
                while (s < end - 4.0) {
                    if (rng.uniform() < 0.12) {
                        s += rng.uniform(6.0, 15.0);
                        continue;
                    }
                    const double front = std::min(rng.uniform(12.0, 30.0), end - s);
                    double h = base_h * rng.uniform(0.7, 1.3);
                    if (rng.uniform() < 0.04) h = rng.uniform(50.0, 90.0);
                    const Eigen::Vector2d p0 = a + u * s, p1 = a + u * (s + front);
                    const std::vector<Eigen::Vector2d> ring = {p0, p1, p1 + in * depth, p0 + in * depth};
                    const double r = rng.uniform();
                    const int mode = r < 0.06 ? 2 : r < 0.2 ? 1 : 0;
                    no_height += mode == 2;
                    levels_only += mode == 1;
                    polygon(ring, h, mode);
                    s += front;
                }
            }
        }
    b += "\n]}\n";

    std::string r = "{\"type\":\"FeatureCollection\",\"name\":\"roads\",\"features\":[\n";
    int roads = 0;
    auto line = [&](bool along_y, int index) {
        std::string f = roads ? ",\n" : "";
        const bool major = index % 3 == 0;
        f += "{\"type\":\"Feature\",\"properties\":{\"highway\":\"";
        f += major ? "primary" : "residential";
        f += "\",\"name\":\"";
        f += (along_y ? "Street " : "Avenue ") + std::to_string(index);
        f += "\"},\"geometry\":{\"type\":\"LineString\",\"coordinates\":[";
        const std::vector<double> &cross = along_y ? cy : cx;
        const double fixed = along_y ? cx[index] : cy[index];
        for (size_t k = 0; k < cross.size(); ++k)
            f += (k ? "," : "") + (along_y ? to_ll(fixed, cross[k]) : to_ll(cross[k], fixed));
        f += "]}}";
        r += f;
        ++roads;
    };
    for (size_t i = 0; i < cx.size(); ++i) line(true, static_cast<int>(i));
    for (size_t j = 0; j < cy.size(); ++j) line(false, static_cast<int>(j));
    r += "\n]}\n";
    write_file_atomic(dir + "/buildings.geojson", b);
    write_file_atomic(dir + "/roads.geojson", r);
    char buf[256];
    std::snprintf(
        buf, sizeof buf,
        "generated city: %d x %d blocks, %d buildings (%d with levels only, %d without height), %d open "
        "squares, %d streets",
        opt.blocks_x, opt.blocks_y, buildings, levels_only, no_height, squares, roads);
    return buf;
}

void generate_nav(const std::string &path, const ut::gnss::GpsTime &day, std::uint64_t seed) {
    Rng rng(seed * 15485863u + 5u);
    constexpr double kMu = 3.986005e14;
    const ut::gnss::GpsTime t0 =
        ut::gnss::GpsTime{day.week, std::floor(day.tow_s / 86400.0) * 86400.0}.normalised();
    std::string out;
    auto hline = [](const std::string &c, const std::string &label) {
        std::string s = c.substr(0, 60);
        s.resize(60, ' ');
        return s + label + "\n";
    };
    int y, mo, d, hh, mi;
    double sec;
    gps_to_calendar(t0, &y, &mo, &d, &hh, &mi, &sec);
    char buf[160];
    out += hline("     3.03           N: GNSS NAV DATA    M: MIXED", "RINEX VERSION / TYPE");
    std::snprintf(buf, sizeof buf, "%-20s%-20s%04d%02d%02d %02d%02d%02d GPS", "utrench-sim", "UrbanTrench", y,
                  mo, d, 0, 0, 0);
    out += hline(buf, "PGM / RUN BY / DATE");
    out += hline("synthetic nominal constellation, not a real broadcast", "COMMENT");
    out += hline("GPSA   1.1176E-08 -1.4901E-08 -5.9605E-08  1.1921E-07", "IONOSPHERIC CORR");
    out += hline("GPSB   1.1059E+05 -3.2768E+04 -2.6214E+05  4.5875E+05", "IONOSPHERIC CORR");
    out += hline("    18", "LEAP SECONDS");
    out += hline("", "END OF HEADER");
    struct Sat {
        char sys;
        int prn;
        double sqrt_a, inc, raan0, arg_lat0, e, omega, af0, af1, tgd;
    };
    std::vector<Sat> sats;
    for (int p = 0; p < 6; ++p)
        for (int j = 0; j < 4; ++j) {
            Sat s{'G',
                  p * 4 + j + 1,
                  std::sqrt(26559.7e3),
                  55.0 * kPi / 180.0,
                  p * kPi / 3.0,
                  (j * 90.0 + p * 30.0) * kPi / 180.0,
                  rng.uniform(0.001, 0.015),
                  rng.uniform(0.0, 2.0 * kPi),
                  rng.uniform(-3e-4, 3e-4),
                  rng.uniform(-5e-12, 5e-12),
                  rng.uniform(-1e-8, 1e-8)};
            sats.push_back(s);
        }
    for (int p = 0; p < 3; ++p)
        for (int j = 0; j < 8; ++j) {
            Sat s{'E',
                  p * 8 + j + 1,
                  std::sqrt(29599.8e3),
                  56.0 * kPi / 180.0,
                  p * 2.0 * kPi / 3.0 + 0.4,
                  (j * 45.0 + p * 15.0) * kPi / 180.0,
                  rng.uniform(0.0001, 0.001),
                  rng.uniform(0.0, 2.0 * kPi),
                  rng.uniform(-3e-4, 3e-4),
                  rng.uniform(-5e-12, 5e-12),
                  rng.uniform(-3e-9, 3e-9)};
            sats.push_back(s);
        }
    const double omega_dot = -8.0e-9;
    for (int rec = 0; rec <= 12; ++rec) {
        const ut::gnss::GpsTime toe = t0.plus_seconds(rec * 7200.0).normalised();
        const double dt_ref = rec * 7200.0;
        gps_to_calendar(toe, &y, &mo, &d, &hh, &mi, &sec);
        for (const Sat &s : sats) {
            const double n = std::sqrt(kMu) / (s.sqrt_a * s.sqrt_a * s.sqrt_a);
            const double m0 = std::remainder(s.arg_lat0 - s.omega + n * dt_ref, 2.0 * kPi);
            const double raan = std::remainder(s.raan0 + omega_dot * dt_ref, 2.0 * kPi);
            const double af0 = s.af0 + s.af1 * dt_ref;
            std::snprintf(buf, sizeof buf, "%c%02d %04d %02d %02d %02d %02d %02d", s.sys, s.prn, y, mo, d, hh,
                          mi, static_cast<int>(sec));
            out += buf + nav_field(af0) + nav_field(s.af1) + nav_field(0.0) + "\n";
            auto row = [&](double a, double b2, double c, double dd) {
                out += "    " + nav_field(a) + nav_field(b2) + nav_field(c) + nav_field(dd) + "\n";
            };
            const int iod = rec + 1;
            row(iod, 0.0, 0.0, m0);
            row(0.0, s.e, 0.0, s.sqrt_a);
            row(toe.tow_s, 0.0, raan, 0.0);
            row(s.inc, 0.0, s.omega, omega_dot);
            if (s.sys == 'G') {
                row(0.0, 1.0, toe.week, 0.0);
                row(2.0, 0.0, s.tgd, iod);
                out += "    " + nav_field(toe.tow_s) + nav_field(4.0) + "\n";
            } else {
                row(0.0, 513.0, toe.week, 0.0);  // I/NAV E1-B with the E5b/E1 clock
                row(3.12, 0.0, s.tgd, s.tgd);
                out += "    " + nav_field(toe.tow_s) + "\n";
            }
        }
    }
    write_file_atomic(path, out);
}

}  // namespace ut::sim
