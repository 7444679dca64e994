#include "stations.hpp"

#include <cmath>
#include <memory>
#include <stdexcept>

#include <gdal.h>
#include <ogr_api.h>

namespace ut::predict {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kRadPerDeg = kPi / 180.0;
constexpr double kEarthRadius_m = 6371008.8;

// Local east/north metres of b relative to a (equirectangular at a's latitude: the arcs
// are tens of metres, where it matches the SDK's tangent plane to well under a millimetre).
void offset_m(const LonLat &a, const LonLat &b, double *east_m, double *north_m) {
    double dlon = b.lon_deg - a.lon_deg;
    if (dlon > 180.0) dlon -= 360.0;
    if (dlon < -180.0) dlon += 360.0;
    *east_m = dlon * kRadPerDeg * kEarthRadius_m * std::cos(a.lat_deg * kRadPerDeg);
    *north_m = (b.lat_deg - a.lat_deg) * kRadPerDeg * kEarthRadius_m;
}

double chord_m(const LonLat &a, const LonLat &b) {
    double e = 0.0, n = 0.0;
    offset_m(a, b, &e, &n);
    return std::hypot(e, n);
}

LonLat lerp(const LonLat &a, const LonLat &b, double t) {
    return {a.lon_deg + t * (b.lon_deg - a.lon_deg), a.lat_deg + t * (b.lat_deg - a.lat_deg)};
}

struct DatasetCloser {
    void operator()(void *ds) const { GDALClose(ds); }
};
}  // namespace

std::vector<Arc> read_arcs(const std::string &map_path, const BBox &bbox) {
    GDALAllRegister();
    const char *drivers[] = {"GPKG", nullptr};
    std::unique_ptr<void, DatasetCloser> ds(
        GDALOpenEx(map_path.c_str(), GDAL_OF_VECTOR | GDAL_OF_READONLY, drivers, nullptr, nullptr));
    if (!ds) throw std::runtime_error("cannot open the trench map " + map_path + " as a GeoPackage");
    OGRLayerH layer = GDALDatasetGetLayerByName(ds.get(), "ut_arcs");
    if (!layer) throw std::runtime_error(map_path + ": no ut_arcs layer (not a trench map?)");
    OGRFeatureDefnH defn = OGR_L_GetLayerDefn(layer);
    const int i_arc = OGR_FD_GetFieldIndex(defn, "arc_id");
    const int i_st = OGR_FD_GetFieldIndex(defn, "stations");
    if (i_arc < 0 || i_st < 0) throw std::runtime_error(map_path + ": ut_arcs lacks arc_id or stations");
    std::vector<Arc> arcs;
    OGR_L_ResetReading(layer);
    OGRFeatureH f;
    while ((f = OGR_L_GetNextFeature(layer)) != nullptr) {
        Arc arc;
        arc.arc_id = OGR_F_GetFieldAsInteger64(f, i_arc);
        arc.stations = std::max(1, OGR_F_GetFieldAsInteger(f, i_st));
        OGRGeometryH g = OGR_F_GetGeometryRef(f);
        bool inside = false;
        if (g && wkbFlatten(OGR_G_GetGeometryType(g)) == wkbLineString) {
            const int n = OGR_G_GetPointCount(g);
            for (int i = 0; i < n; ++i) {
                const LonLat p{OGR_G_GetX(g, i), OGR_G_GetY(g, i)};
                inside = inside || bbox.contains(p);
                arc.points.push_back(p);
            }
        }
        OGR_F_Destroy(f);
        if (inside && arc.points.size() >= 2) arcs.push_back(std::move(arc));
    }
    return arcs;
}

double polyline_length_m(const std::vector<LonLat> &points) {
    double len = 0.0;
    for (std::size_t i = 1; i < points.size(); ++i) len += chord_m(points[i - 1], points[i]);
    return len;
}

LonLat point_along(const std::vector<LonLat> &points, double along_m) {
    double s = 0.0;
    for (std::size_t i = 1; i < points.size(); ++i) {
        const double c = chord_m(points[i - 1], points[i]);
        if (s + c >= along_m && c > 0.0) return lerp(points[i - 1], points[i], std::fmax(along_m - s, 0.0) / c);
        s += c;
    }
    return points.back();
}

std::vector<LonLat> sub_polyline(const std::vector<LonLat> &points, double from_m, double to_m) {
    std::vector<LonLat> out{point_along(points, from_m)};
    double s = 0.0;
    for (std::size_t i = 1; i < points.size(); ++i) {
        s += chord_m(points[i - 1], points[i]);
        if (s > from_m && s < to_m) out.push_back(points[i]);
    }
    out.push_back(point_along(points, to_m));
    return out;
}

std::vector<Station> make_stations(const ut_map *map, const std::vector<Arc> &arcs, double spacing_m,
                                   std::map<std::string, long> *warnings) {
    std::vector<Station> out;
    ut_match candidates[16];
    for (const Arc &arc : arcs) {
        const double len = polyline_length_m(arc.points);
        if (!(len > 0.0)) {
            ++(*warnings)["arc of zero length skipped"];
            continue;
        }
        const int n = spacing_m > 0.0 ? std::max(1, static_cast<int>(std::lround(len / spacing_m))) : arc.stations;
        for (int k = 0; k < n; ++k) {
            Station st;
            st.arc_id = arc.arc_id;
            st.index = k;
            st.along_m = (k + 0.5) * len / n;
            st.point = point_along(arc.points, st.along_m);
            st.piece = sub_polyline(arc.points, k * len / n, (k + 1) * len / n);
            size_t count = 0;
            const ut_status s =
                ut_map_candidates(map, st.point.lat_deg, st.point.lon_deg, std::nan(""), 1.0, candidates, 16, &count);
            bool found = false;
            for (size_t i = 0; s == UT_OK && i < count; ++i)
                if (candidates[i].arc_id == arc.arc_id) {
                    st.street.trench = candidates[i].trench;
                    st.street.street_azimuth_deg = candidates[i].street_azimuth_deg;
                    st.street.w_left_spread_m = candidates[i].w_left_spread_m;
                    st.street.w_right_spread_m = candidates[i].w_right_spread_m;
                    found = true;
                    break;
                }
            if (!found) {
                ++(*warnings)["station whose arc the SDK does not match within 1 m, skipped"];
                continue;
            }
            out.push_back(std::move(st));
        }
    }
    return out;
}

}  // namespace ut::predict
