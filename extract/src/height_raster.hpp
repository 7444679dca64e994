// Facade heights from a height raster (utrench-extract --height-raster / --dsm --dtm): a
// normalised surface model (nDSM, heights above the ground) or a surface model with its
// terrain model, any raster GDAL reads, in any CRS.
#pragma once

#include <memory>
#include <string>

#include <ogr_geometry.h>
#include <ogr_spatialref.h>

namespace ut {
namespace extract {

class HeightRaster {
  public:
    // ndsm_path alone, or dsm_path with dtm_path (height = DSM - DTM). Throws Error on an
    // unreadable raster or one without a CRS.
    HeightRaster(const std::string &ndsm_path, const std::string &dsm_path, const std::string &dtm_path,
                 const OGRSpatialReference &metric);
    ~HeightRaster();
    HeightRaster(const HeightRaster &) = delete;
    HeightRaster &operator=(const HeightRaster &) = delete;

    // The facade height of a footprint (metric CRS): the median of samples taken inside
    // the outline, kInsetM from each wall, every kStepM along it. The inset keeps the
    // samples off the wall's edge (and off the street's trees); the median ignores roof
    // furniture, a chimney or a tree over the roof, on up to half of the samples. NaN when
    // fewer than kMinSamples samples are valid (no data, off the raster, or below 1 m).
    double facade_height_m(const OGRGeometry &footprint, long *samples_used = nullptr) const;

    static constexpr double kInsetM = 1.0;
    static constexpr double kStepM = 2.0;
    static constexpr int kMinSamples = 3;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace extract
}  // namespace ut
