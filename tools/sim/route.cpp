#include "route.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <stdexcept>

#include <ogr_spatialref.h>
#include <ogrsf_frmts.h>

#include "core/geodesy.hpp"
#include "rng.hpp"

namespace ut::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;

struct Edge {
    int from = 0, to = 0;
    std::vector<Eigen::Vector2d> pts;  // from -> to
    std::int64_t road = 0;
    double length_m = 0.0;
    double score = 0.0;
};

// The path driven so far, as one polyline with the road of each segment.
struct Path {
    std::vector<Eigen::Vector2d> pts;
    std::vector<double> cum;             // distance at each point
    std::vector<std::int64_t> seg_road;  // per segment
    std::vector<double> stops;           // distances where the car stops (sorted)

    void append(const std::vector<Eigen::Vector2d> &p, std::int64_t road) {
        for (size_t i = 0; i < p.size(); ++i) {
            if (!pts.empty() && (p[i] - pts.back()).norm() < 1e-6) continue;
            if (!pts.empty()) seg_road.push_back(road);
            cum.push_back(pts.empty() ? 0.0 : cum.back() + (p[i] - pts.back()).norm());
            pts.push_back(p[i]);
        }
    }
    double length() const { return cum.empty() ? 0.0 : cum.back(); }
    // Point, unit direction and road at distance s.
    void at(double s, Eigen::Vector2d *p, Eigen::Vector2d *dir, std::int64_t *road) const {
        s = std::clamp(s, 0.0, length());
        size_t i = static_cast<size_t>(std::upper_bound(cum.begin(), cum.end(), s) - cum.begin());
        i = std::clamp<size_t>(i, 1, pts.size() - 1);
        const double seg = cum[i] - cum[i - 1];
        const double w = seg > 0 ? (s - cum[i - 1]) / seg : 0.0;
        *p = pts[i - 1] + w * (pts[i] - pts[i - 1]);
        *dir = (pts[i] - pts[i - 1]).normalized();
        *road = seg_road[i - 1];
    }
};

// Runs the speed and lane model along a path that `extend` lengthens on demand.
std::vector<VehicleState> drive(Path &path, const DriveOptions &opt, Rng &rng,
                                const std::function<bool(Path &)> &extend) {
    std::vector<VehicleState> out;
    const double dt = 1.0 / opt.rate_hz;
    const auto n = static_cast<size_t>(std::floor(opt.duration_s * opt.rate_hz + 1e-9)) + 1;
    out.reserve(n);
    double s = 0.0, v = 0.0, dwell = 0.0, wander = 0.0;
    double cruise = rng.uniform(opt.cruise_min_m_s, opt.cruise_max_m_s);
    double next_cruise_change = 0.0;
    size_t next_stop = 0;
    for (size_t k = 0; k < n; ++k) {
        while (path.length() - s < 400.0 && extend(path)) {
        }
        const double t = static_cast<double>(k) * dt;
        if (t >= next_cruise_change) {
            cruise = rng.uniform(opt.cruise_min_m_s, opt.cruise_max_m_s);
            next_cruise_change = t + rng.uniform(15.0, 40.0);
        }
        VehicleState st;
        st.t_s = t;
        Eigen::Vector2d p, dir;
        path.at(s, &p, &dir, &st.arc_id);
        st.centre_m = p;
        st.heading_deg = std::fmod(std::atan2(dir.x(), dir.y()) * 180.0 / kPi + 360.0, 360.0);
        st.speed_m_s = v;
        st.lateral_offset_m = opt.lane_offset_m + wander;
        const Eigen::Vector2d left(-dir.y(), dir.x());
        st.pos_m = p + left * st.lateral_offset_m;
        out.push_back(st);

        // Ornstein-Uhlenbeck wander, advanced only while moving (a parked car stays put).
        if (v > 0.1) {
            const double a = std::exp(-dt / opt.lateral_tau_s);
            wander = a * wander + opt.lateral_sigma_m * std::sqrt(1.0 - a * a) * rng.normal();
        }
        // Speed: brake for the next stop (or the end of the path), else approach cruise.
        double stop_at = path.length();
        while (next_stop < path.stops.size() && path.stops[next_stop] < s - 0.5) ++next_stop;
        if (next_stop < path.stops.size()) stop_at = std::min(stop_at, path.stops[next_stop]);
        const double to_stop = stop_at - s;
        if (dwell > 0.0) {
            dwell -= dt;
            v = 0.0;
            if (dwell <= 0.0 && next_stop < path.stops.size()) ++next_stop;
            continue;
        }
        if (to_stop < 0.5 && v < 0.6) {
            v = 0.0;
            if (stop_at < path.length()) dwell = rng.uniform(opt.stop_min_s, opt.stop_max_s);
            continue;
        }
        const double v_brake = std::sqrt(2.0 * opt.decel_m_s2 * std::max(0.0, to_stop - 0.3));
        const double target = std::min(cruise, v_brake);
        if (v < target)
            v = std::min(target, v + opt.accel_m_s2 * dt);
        else
            v = std::max(target, v - 1.5 * opt.decel_m_s2 * dt);
        s = std::min(s + v * dt, path.length());
    }
    return out;
}

}  // namespace

double both_sides_score(const Scene &scene, const std::vector<Eigen::Vector2d> &line, double reach_m) {
    int samples = 0, both = 0;
    for (size_t i = 1; i < line.size(); ++i) {
        const Eigen::Vector2d d = line[i] - line[i - 1];
        const double len = d.norm();
        if (len < 1e-6) continue;
        const Eigen::Vector2d u = d / len, left(-u.y(), u.x());
        for (double w = 5.0; w < len; w += 10.0) {
            const Eigen::Vector2d p = line[i - 1] + u * w;
            ++samples;
            const bool l = scene.first_facing(p, left, reach_m, 2.0).hit;
            const bool r = scene.first_facing(p, -left, reach_m, 2.0).hit;
            both += l && r;
        }
    }
    return samples ? static_cast<double>(both) / samples : 0.0;
}

std::vector<VehicleState> auto_drive(const std::vector<RoadLine> &roads, const Scene &scene,
                                     const DriveOptions &opt, std::string *description) {
    // Nodes: line ends and every vertex shared by two lines (or met twice), keyed on a
    // centimetre grid so that separately digitised lines join.
    auto key = [](const Eigen::Vector2d &p) {
        return std::make_pair(static_cast<long long>(std::llround(p.x() * 100.0)),
                              static_cast<long long>(std::llround(p.y() * 100.0)));
    };
    std::map<std::pair<long long, long long>, int> uses;
    for (const auto &r : roads)
        for (const auto &p : r.points) ++uses[key(p)];
    std::map<std::pair<long long, long long>, int> node_of;
    std::vector<Eigen::Vector2d> nodes;
    auto node = [&](const Eigen::Vector2d &p) {
        auto it = node_of.find(key(p));
        if (it != node_of.end()) return it->second;
        node_of[key(p)] = static_cast<int>(nodes.size());
        nodes.push_back(p);
        return static_cast<int>(nodes.size()) - 1;
    };
    std::vector<Edge> edges;
    for (const auto &r : roads) {
        if (r.points.size() < 2) continue;
        Edge e;
        e.road = r.id;
        e.from = node(r.points.front());
        e.pts.push_back(r.points.front());
        for (size_t i = 1; i < r.points.size(); ++i) {
            e.pts.push_back(r.points[i]);
            const bool last = i + 1 == r.points.size();
            if (last || uses[key(r.points[i])] >= 2) {
                e.to = node(r.points[i]);
                for (size_t j = 1; j < e.pts.size(); ++j) e.length_m += (e.pts[j] - e.pts[j - 1]).norm();
                if (e.length_m > 1.0 && e.from != e.to) edges.push_back(e);
                Edge next;
                next.road = r.id;
                next.from = node(r.points[i]);
                next.pts.push_back(r.points[i]);
                e = next;
            }
        }
    }
    if (edges.empty()) throw std::runtime_error("the road layer has no line long enough to drive on");
    std::vector<std::vector<std::pair<int, bool>>> adjacent(nodes.size());  // (edge, forward)
    for (size_t i = 0; i < edges.size(); ++i) {
        edges[i].score = both_sides_score(scene, edges[i].pts);
        adjacent[edges[i].from].emplace_back(static_cast<int>(i), true);
        adjacent[edges[i].to].emplace_back(static_cast<int>(i), false);
    }
    Rng rng(opt.seed * 7919u + 17u);
    auto weight = [&](const Edge &e) {
        return (0.05 + e.score) * (0.05 + e.score) * std::min(e.length_m, 200.0);
    };
    auto pick = [&](const std::vector<double> &w) {
        double total = 0.0;
        for (double x : w) total += x;
        double r = rng.uniform() * total;
        for (size_t i = 0; i < w.size(); ++i) {
            if (r < w[i]) return i;
            r -= w[i];
        }
        return w.size() - 1;
    };
    std::vector<double> w0;
    for (const auto &e : edges) w0.push_back(weight(e));
    int cur = static_cast<int>(pick(w0));
    bool fwd = rng.uniform() < 0.5;
    Path path;
    double scored_m = 0.0, total_m = 0.0;
    int turns = 0, planned_stops = 0;
    auto add_edge = [&](int ei, bool forward) {
        std::vector<Eigen::Vector2d> pts = edges[ei].pts;
        if (!forward) std::reverse(pts.begin(), pts.end());
        path.append(pts, edges[ei].road);
        scored_m += edges[ei].score * edges[ei].length_m;
        total_m += edges[ei].length_m;
    };
    add_edge(cur, fwd);
    auto extend = [&](Path &) {
        const int at = fwd ? edges[cur].to : edges[cur].from;
        std::vector<std::pair<int, bool>> options;
        for (const auto &a : adjacent[at])
            if (a.first != cur) options.push_back(a);
        if (options.empty()) options.emplace_back(cur, !fwd);  // dead end: turn back
        std::vector<double> w;
        for (const auto &o : options) w.push_back(weight(edges[o.first]));
        const auto chosen = options[pick(w)];
        if (adjacent[at].size() >= 3 && rng.uniform() < opt.stop_probability) {
            path.stops.push_back(path.length());
            ++planned_stops;
        }
        if (options.size() > 1) ++turns;
        cur = chosen.first;
        fwd = chosen.second;
        add_edge(cur, fwd);
        return true;
    };
    auto states = drive(path, opt, rng, extend);
    if (description) {
        char buf[256];
        std::snprintf(buf, sizeof buf,
                      "automatic drive: %zu road edges in the graph, %.0f m planned, %.0f%% of it with "
                      "buildings on both sides, %d intersections passed, %d planned stops",
                      edges.size(), total_m, total_m > 0 ? 100.0 * scored_m / total_m : 0.0, turns,
                      planned_stops);
        *description = buf;
    }
    return states;
}

std::vector<VehicleState> drive_line(const RoadLine &line, const DriveOptions &opt) {
    if (line.points.size() < 2) throw std::runtime_error("the route line has fewer than two points");
    Rng rng(opt.seed * 7919u + 29u);
    Path path;
    bool forward = true;
    auto extend = [&](Path &p) {
        std::vector<Eigen::Vector2d> pts = line.points;
        if (!forward) std::reverse(pts.begin(), pts.end());
        p.stops.push_back(p.length());
        p.append(pts, line.id);
        forward = !forward;
        return p.length() < 1e7;
    };
    path.append(line.points, line.id);
    forward = false;
    return drive(path, opt, rng, extend);
}

std::vector<VehicleState> follow_trajectory(const ut::gnss::Truth &truth, const ut::gnss::GpsTime &start,
                                            const DriveOptions &opt,
                                            const std::function<void(double, double, double *, double *)> &from_lonlat) {
    const auto n = static_cast<std::size_t>(std::floor(opt.duration_s * opt.rate_hz + 1e-9));
    auto at = [&](double t_s, Eigen::Vector2d *xy, double *h_m) {
        const auto p = truth.position_at(start.plus_seconds(t_s));
        if (!p) return false;
        const ut::Geodetic g = ut::ecef_to_geodetic(*p);
        from_lonlat(g.lon_rad * 180.0 / kPi, g.lat_rad * 180.0 / kPi, &xy->x(), &xy->y());
        if (h_m) *h_m = g.height_m;
        return true;
    };
    std::vector<VehicleState> out;
    out.reserve(n);
    double last_heading = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
        VehicleState v;
        v.t_s = static_cast<double>(k) / opt.rate_hz;
        if (!at(v.t_s, &v.pos_m, &v.ellipsoidal_height_m))
            throw std::runtime_error("the trajectory does not cover t = " + std::to_string(v.t_s) +
                                     " s after the start");
        v.centre_m = v.pos_m;
        Eigen::Vector2d a = v.pos_m, b = v.pos_m;
        double ta = v.t_s, tb = v.t_s;
        if (at(v.t_s - 0.5, &a, nullptr)) ta -= 0.5;
        if (at(v.t_s + 0.5, &b, nullptr)) tb += 0.5;
        const Eigen::Vector2d d = b - a;
        v.speed_m_s = tb > ta ? d.norm() / (tb - ta) : 0.0;
        // Standing still, the heading of the last motion.
        if (d.norm() > 0.2) last_heading = std::fmod(std::atan2(d.x(), d.y()) * 180.0 / kPi + 360.0, 360.0);
        v.heading_deg = last_heading;
        v.arc_id = 0;
        out.push_back(v);
    }
    return out;
}

RoadLine read_route_line(const std::string &path, const std::string &layer_name,
                         const std::function<void(double, double, double *, double *)> &from_lonlat) {
    GDALAllRegister();
    std::unique_ptr<GDALDataset> ds(
        static_cast<GDALDataset *>(GDALOpenEx(path.c_str(), GDAL_OF_VECTOR, nullptr, nullptr, nullptr)));
    if (!ds) throw std::runtime_error("cannot open route file '" + path + "'");
    OGRLayer *layer = layer_name.empty() ? ds->GetLayer(0) : ds->GetLayerByName(layer_name.c_str());
    if (!layer) throw std::runtime_error("route file '" + path + "' has no layer '" + layer_name + "'");
    OGRSpatialReference wgs84;
    wgs84.importFromEPSG(4326);
    wgs84.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    std::unique_ptr<OGRCoordinateTransformation> ct;
    if (const OGRSpatialReference *src = layer->GetSpatialRef()) {
        if (!src->IsSame(&wgs84)) ct.reset(OGRCreateCoordinateTransformation(src, &wgs84));
    }
    layer->ResetReading();
    while (OGRFeature *f = layer->GetNextFeature()) {
        std::unique_ptr<OGRFeature> feat(f);
        const OGRGeometry *g = feat->GetGeometryRef();
        if (!g) continue;
        const OGRLineString *ls = nullptr;
        const auto type = wkbFlatten(g->getGeometryType());
        if (type == wkbLineString)
            ls = g->toLineString();
        else if (type == wkbMultiLineString && g->toMultiLineString()->getNumGeometries() > 0)
            ls = g->toMultiLineString()->getGeometryRef(0);
        if (!ls || ls->getNumPoints() < 2) continue;
        RoadLine out;
        out.id = feat->GetFID();
        for (int i = 0; i < ls->getNumPoints(); ++i) {
            double lon = ls->getX(i), lat = ls->getY(i);
            if (ct && !ct->Transform(1, &lon, &lat))
                throw std::runtime_error("cannot reproject the route line");
            double x, y;
            from_lonlat(lon, lat, &x, &y);
            if (!out.points.empty() && (out.points.back() - Eigen::Vector2d(x, y)).norm() < 1e-6) continue;
            out.points.emplace_back(x, y);
        }
        if (out.points.size() >= 2) return out;
    }
    throw std::runtime_error("route file '" + path + "' has no line feature");
}

}  // namespace ut::sim
