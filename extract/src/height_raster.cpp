#include "height_raster.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include <gdal_priv.h>

#include "urbantrench/extract/layers.hpp"

namespace ut {
namespace extract {

namespace {

struct DatasetCloser {
    void operator()(GDALDataset *d) const { GDALClose(d); }
};
using DatasetPtr = std::unique_ptr<GDALDataset, DatasetCloser>;

// One raster band with its georeferencing, sampled at metric points.
struct Grid {
    DatasetPtr ds;
    GDALRasterBand *band = nullptr;
    double gt[6] = {0, 1, 0, 0, 0, 1}, inv[6] = {0, 1, 0, 0, 0, 1};
    bool has_nodata = false;
    double nodata = 0.0;
    std::unique_ptr<OGRCoordinateTransformation> from_metric;

    Grid(const std::string &path, const char *role, const OGRSpatialReference &metric) {
        ds.reset(static_cast<GDALDataset *>(
            GDALOpenEx(path.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY, nullptr, nullptr, nullptr)));
        if (!ds)
            throw Error(std::string(role) + " '" + path +
                        "' is not a raster GDAL reads: " + CPLGetLastErrorMsg());
        if (ds->GetRasterCount() < 1) throw Error(std::string(role) + " '" + path + "' has no band");
        band = ds->GetRasterBand(1);
        if (ds->GetGeoTransform(gt) != CE_None || !GDALInvGeoTransform(gt, inv))
            throw Error(std::string(role) + " '" + path + "' has no usable geotransform");
        const OGRSpatialReference *srs = ds->GetSpatialRef();
        if (!srs) throw Error(std::string(role) + " '" + path + "' has no CRS");
        OGRSpatialReference own(*srs);
        if (own.IsCompound()) own.StripVertical();
        own.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
        from_metric.reset(OGRCreateCoordinateTransformation(&metric, &own));
        if (!from_metric)
            throw Error(std::string(role) + " '" + path + "': cannot transform the map's CRS to its CRS");
        int ok = 0;
        nodata = band->GetNoDataValue(&ok);
        has_nodata = ok != 0;
    }

    // NaN off the raster, on no data or on a read error.
    double at(double x_metric, double y_metric) const {
        double x = x_metric, y = y_metric;
        if (!from_metric->Transform(1, &x, &y)) return NAN;
        const double px = inv[0] + inv[1] * x + inv[2] * y, py = inv[3] + inv[4] * x + inv[5] * y;
        if (!(px >= 0.0) || !(py >= 0.0) || px >= band->GetXSize() || py >= band->GetYSize()) return NAN;
        double v = NAN;
        if (band->RasterIO(GF_Read, static_cast<int>(px), static_cast<int>(py), 1, 1, &v, 1, 1, GDT_Float64,
                           0, 0, nullptr) != CE_None)
            return NAN;
        if (!std::isfinite(v) || (has_nodata && v == nodata)) return NAN;
        return v;
    }
};

void ring_samples(const OGRLinearRing &ring, bool ccw_wanted, std::vector<std::pair<double, double>> *out) {
    const int n = ring.getNumPoints();
    if (n < 4) return;
    // Into the building: left of the edges of a counter-clockwise exterior ring, and of a
    // clockwise hole (ccw_wanted false); the other orientation flips the side.
    const bool ccw = !ring.isClockwise();
    const double side = ccw == ccw_wanted ? 1.0 : -1.0;
    for (int i = 0; i + 1 < n; ++i) {
        const double x0 = ring.getX(i), y0 = ring.getY(i), x1 = ring.getX(i + 1), y1 = ring.getY(i + 1);
        const double len = std::hypot(x1 - x0, y1 - y0);
        if (!(len > 2.0 * HeightRaster::kInsetM)) continue;  // too short to sample inside it
        const double ux = (x1 - x0) / len, uy = (y1 - y0) / len;
        const double nx = -uy * side, ny = ux * side;  // left normal, flipped for the other orientation
        const int k = std::max(1, static_cast<int>(std::floor(len / HeightRaster::kStepM)));
        for (int j = 0; j < k; ++j) {
            const double t = (j + 0.5) * len / k;
            out->push_back(
                {x0 + ux * t + nx * HeightRaster::kInsetM, y0 + uy * t + ny * HeightRaster::kInsetM});
        }
    }
}

}  // namespace

struct HeightRaster::Impl {
    std::unique_ptr<Grid> top, ground;  // top: nDSM or DSM; ground: DTM or none
};

HeightRaster::HeightRaster(const std::string &ndsm_path, const std::string &dsm_path, const std::string &dtm_path,
                           const OGRSpatialReference &metric)
    : impl_(std::make_unique<Impl>()) {
    GDALAllRegister();
    if (!ndsm_path.empty()) {
        impl_->top = std::make_unique<Grid>(ndsm_path, "--height-raster", metric);
    } else {
        impl_->top = std::make_unique<Grid>(dsm_path, "--dsm", metric);
        impl_->ground = std::make_unique<Grid>(dtm_path, "--dtm", metric);
    }
}

HeightRaster::~HeightRaster() = default;

double HeightRaster::facade_height_m(const OGRGeometry &footprint, long *samples_used) const {
    std::vector<std::pair<double, double>> pts;
    auto polygon = [&](const OGRPolygon &p) {
        if (const OGRLinearRing *r = p.getExteriorRing()) ring_samples(*r, true, &pts);
        for (int i = 0; i < p.getNumInteriorRings(); ++i) ring_samples(*p.getInteriorRing(i), false, &pts);
    };
    const auto type = wkbFlatten(footprint.getGeometryType());
    if (type == wkbPolygon) {
        polygon(*footprint.toPolygon());
    } else if (type == wkbMultiPolygon) {
        for (const OGRPolygon *p : *footprint.toMultiPolygon()) polygon(*p);
    }
    std::vector<double> h;
    for (const auto &p : pts) {
        if (!footprint.Contains(std::make_unique<OGRPoint>(p.first, p.second).get()))
            continue;  // a narrow wing
        double v = impl_->top->at(p.first, p.second);
        if (impl_->ground) v -= impl_->ground->at(p.first, p.second);
        if (std::isfinite(v) && v >= 1.0) h.push_back(v);
    }
    if (samples_used) *samples_used = static_cast<long>(h.size());
    if (static_cast<int>(h.size()) < kMinSamples) return NAN;
    std::nth_element(h.begin(), h.begin() + static_cast<long>(h.size() / 2), h.end());
    double m = h[h.size() / 2];
    if (h.size() % 2 == 0)
        m = 0.5 * (m + *std::max_element(h.begin(), h.begin() + static_cast<long>(h.size() / 2)));
    return m;
}

}  // namespace extract
}  // namespace ut
