// Buildings of a 3D city model (CityGML, CityJSON): what the extractor keeps of each
// building or building part, and the rule that makes a footprint and a facade height of
// its ground, roof and wall surfaces, shared by the readers of both formats.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace ut {
namespace extract {

struct Model3dPoint {
    double x, y, z;
};
using Model3dRing = std::vector<Model3dPoint>;  // an exterior ring, open or closed

// A footprint ring in the model's CRS (x, y; z dropped), open.
struct Model3dFootprintRing {
    std::vector<double> x, y;
};

// One wall: an edge of the footprint and the heights of the surfaces standing on it (wall
// surfaces, or the roof's edges over it), in the model's CRS and height datum.
struct Model3dWall {
    double x0, y0, x1, y1;  // the footprint edge
    double eave_z;          // the wall's top along the edge, median: where the roof starts above it
                            // (a side wall: the eave; a gable wall: the middle of its verge)
    double ridge_z;         // the highest roof point over the wall or up to kRidgeDepthM behind it
};

// How far behind a wall a roof point still counts as its ridge (a street's satellite sees
// over the wall to the roof behind it, not to the far side of a block).
inline constexpr double kRidgeDepthM = 30.0;
// A surface's edge stands on a footprint edge when both its ends are this close to the
// edge's line in plan (the model's own noise between ground and wall vertices).
inline constexpr double kOnWallM = 0.2;

struct Model3dBuilding {
    std::string id;                           // gml:id / CityJSON object id
    bool is_part = false;                     // a BuildingPart (its own volume and walls)
    std::vector<Model3dFootprintRing> rings;  // polygons whose union is the footprint
    double ground_z = 0.0;                    // terrain at the wall foot, the model's height datum
    double eave_z = 0.0;                      // where the roof starts (flat roof: its top)
    double ridge_z = 0.0;                     // highest roof point
    double measured_height_m = -1.0;          // measuredHeight attribute, -1 when not given
    bool from_surfaces = false;               // ground/roof surfaces given (LoD2); else the solid's extent
    // Per footprint edge with surfaces standing on it, its own heights; an edge without
    // (no wall, no roof edge over it) has none and takes the building's eave_z.
    std::vector<Model3dWall> walls;
};

struct Model3dRead {
    std::string srs_name;  // as the file names it (may be empty)
    std::vector<Model3dBuilding> buildings;
    std::map<std::string, long> warnings;  // skipped/odd objects by reason
};

// The rings of one building by semantic kind; `solid` holds rings without a semantic.
struct Model3dSurfaces {
    std::vector<Model3dRing> ground, roof, wall, solid;
};

// One building from its surfaces, appended to out->buildings (or counted in out->warnings
// and skipped). The footprint comes from the ground surfaces, else from the roofs' plan,
// else (LoD1) from the solid's non-vertical polygons; the ground is the median height of
// the ground surfaces' vertices (else the lowest point); the facade height is the eave:
// the median of each roof surface's lowest point weighted by its plan area (the wall that
// blocks or reflects, not the ridge behind it); LoD1 (no roof): the top. Per footprint edge
// (Model3dWall): the median along the edge of the highest surface edge over it (walls',
// roofs' and, LoD1, the solid's), and the highest roof point over or behind it.
void add_model3d_building(const std::string &id, bool is_part, double measured_height_m,
                          const Model3dSurfaces &s, Model3dRead *out);

}  // namespace extract
}  // namespace ut
