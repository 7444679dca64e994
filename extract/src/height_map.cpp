#include "height_map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include <gdal_alg.h>
#include <gdal_priv.h>
#include <ogr_geometry.h>
#include <ogr_spatialref.h>

#include "urbantrench_tools/safe_output.hpp"

namespace ut {
namespace extract {

namespace {

struct DatasetCloser {
    void operator()(GDALDataset *d) const { GDALClose(d); }
};

OGRLinearRing *ring_of(const Ring &r) {
    auto *ring = new OGRLinearRing();
    for (const XY &p : r) ring->addPoint(p.x_m, p.y_m);
    ring->closeRings();
    return ring;
}

}  // namespace

void write_height_map(const std::string &path, const std::vector<Building> &buildings,
                      const MetricFrame &frame, double cell_m, double max_cells, ut::io::AtomicFile *staged) {
    if (!(cell_m > 0.0)) throw Error("--height-map-cell-m must be > 0");
    if (buildings.empty()) throw Error("--height-map: no buildings to draw");
    double x0 = std::numeric_limits<double>::infinity(), y0 = x0, x1 = -x0, y1 = -x0;
    for (const Building &b : buildings)
        for (const XY &p : b.outer)
            x0 = std::min(x0, p.x_m), y0 = std::min(y0, p.y_m), x1 = std::max(x1, p.x_m),
            y1 = std::max(y1, p.y_m);
    // One cell of margin, the origin on the cell grid.
    x0 = std::floor(x0 / cell_m) * cell_m - cell_m;
    y0 = std::floor(y0 / cell_m) * cell_m - cell_m;
    x1 = std::ceil(x1 / cell_m) * cell_m + cell_m;
    y1 = std::ceil(y1 / cell_m) * cell_m + cell_m;
    const double nx = std::round((x1 - x0) / cell_m), ny = std::round((y1 - y0) / cell_m);
    if (nx * ny > max_cells)
        throw Error("--height-map: " + std::to_string(static_cast<long long>(nx)) + " x " +
                    std::to_string(static_cast<long long>(ny)) + " cells of " + std::to_string(cell_m) +
                    " m is too large; give a larger --height-map-cell-m");

    ut::io::AtomicFile own;
    ut::io::AtomicFile &out = staged ? *staged : own;
    if (const std::string err = out.open(path, ".tif", /*open_stream=*/false); !err.empty()) throw Error(err);
    GDALAllRegister();
    GDALDriver *gtiff = GetGDALDriverManager()->GetDriverByName("GTiff");
    if (!gtiff) throw Error("--height-map: GDAL has no GTiff driver");
    const char *create_options[] = {"COMPRESS=DEFLATE", "TILED=YES", nullptr};
    std::unique_ptr<GDALDataset, DatasetCloser> ds(
        gtiff->Create(out.temp_path().c_str(), static_cast<int>(nx), static_cast<int>(ny), 2, GDT_Float32,
                      const_cast<char **>(create_options)));
    if (!ds) throw Error("--height-map: cannot create " + out.temp_path() + ": " + CPLGetLastErrorMsg());
    double gt[6] = {x0, cell_m, 0.0, y1, 0.0, -cell_m};
    ds->SetGeoTransform(gt);
    ds->SetProjection(frame.wkt().c_str());
    GDALRasterBand *heights = ds->GetRasterBand(1), *facades = ds->GetRasterBand(2);
    heights->SetNoDataValue(0.0);
    heights->SetDescription("facade height above ground, m");
    facades->SetDescription("facade (footprint outline) cells");
    heights->Fill(0.0);
    facades->Fill(0.0);

    // Lowest first, so where footprints overlap the taller one is the one drawn.
    std::vector<size_t> order(buildings.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(),
                     [&](size_t a, size_t b) { return buildings[a].height_m < buildings[b].height_m; });
    std::vector<std::unique_ptr<OGRGeometry>> polys, outlines;
    std::vector<OGRGeometryH> poly_h, line_h;
    std::vector<double> burn_h, burn_1;
    for (size_t i : order) {
        const Building &b = buildings[i];
        auto poly = std::make_unique<OGRPolygon>();
        poly->addRingDirectly(ring_of(b.outer));
        for (const Ring &h : b.holes) poly->addRingDirectly(ring_of(h));
        auto lines = std::make_unique<OGRMultiLineString>();
        for (int r = 0; r < 1 + poly->getNumInteriorRings(); ++r) {
            const OGRLinearRing *ring = r == 0 ? poly->getExteriorRing() : poly->getInteriorRing(r - 1);
            OGRLineString ls(*ring);
            lines->addGeometry(&ls);
        }
        poly_h.push_back(OGRGeometry::ToHandle(poly.get()));
        line_h.push_back(OGRGeometry::ToHandle(lines.get()));
        burn_h.push_back(b.height_m);
        burn_1.push_back(1.0);
        polys.push_back(std::move(poly));
        outlines.push_back(std::move(lines));
    }
    int band1 = 1, band2 = 2;
    CPLErr e =
        GDALRasterizeGeometries(GDALDataset::ToHandle(ds.get()), 1, &band1, static_cast<int>(poly_h.size()),
                                poly_h.data(), nullptr, nullptr, burn_h.data(), nullptr, nullptr, nullptr);
    const char *touched[] = {"ALL_TOUCHED=TRUE", nullptr};
    if (e == CE_None)
        e = GDALRasterizeGeometries(GDALDataset::ToHandle(ds.get()), 1, &band2,
                                    static_cast<int>(line_h.size()), line_h.data(), nullptr, nullptr,
                                    burn_1.data(), const_cast<char **>(touched), nullptr, nullptr);
    if (e != CE_None) throw Error(std::string("--height-map: rasterising failed: ") + CPLGetLastErrorMsg());
    CPLErrorReset();
    ds->FlushCache();
    ds.reset();  // closes the file: every block on disk before the rename
    if (CPLGetLastErrorType() == CE_Failure)
        throw Error(std::string("--height-map: writing failed (disk full?): ") + CPLGetLastErrorMsg());
    if (const std::string err = staged ? out.finish_writing() : out.commit(); !err.empty())
        throw Error("--height-map: " + err);
}

}  // namespace extract
}  // namespace ut
