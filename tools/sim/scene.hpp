// The simulator's 3D city: buildings as vertical prisms (footprint x height) over a flat
// ground, in a local metric frame (x east, y north, z up, metres). The ray tracer asks it
// two kinds of questions: does a straight 3D ray cross a building before it climbs above
// every roof, and which facades does the antenna see. Both walk a uniform 2D grid over
// the footprint edges, so a query costs the cells the ray crosses, not the whole city.
//
// This is deliberately independent of the SDK's trench model: it never looks at streets,
// only at footprints.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace ut::sim {

struct Building {
    // Closed ring without the repeated first vertex; either orientation. Holes (courtyards)
    // are extra rings of the same building.
    std::vector<std::vector<Eigen::Vector2d>> rings;
    double height_m = 0.0;  // roof above the ground
};

// One footprint edge seen as a wall: a vertical finite mirror from the ground to the roof.
struct Facade {
    Eigen::Vector2d a, b;
    Eigen::Vector2d dir;     // unit, a -> b
    Eigen::Vector2d normal;  // unit, horizontal, pointing out of the building material
    double length_m = 0.0;
    double height_m = 0.0;
    int building = -1;
};

// Where a ray first crosses a facade below its roof.
struct RayHit {
    bool hit = false;
    double s_m = 0.0;  // horizontal distance from the ray origin
    int facade = -1;
};

class Scene {
  public:
    Scene() = default;
    // cell_m: grid cell size; about the typical edge length keeps cells short-listed.
    explicit Scene(std::vector<Building> buildings, double cell_m = 8.0);

    const std::vector<Facade> &facades() const { return facades_; }
    const std::vector<Building> &buildings() const { return buildings_; }
    double max_height_m() const { return max_height_m_; }
    bool empty() const { return facades_.empty(); }

    // A ray from origin (x, y, z) with horizontal unit direction d and slope dz/ds
    // (metres up per horizontal metre), for s in (s_min, s_max]. It is blocked where it
    // crosses an edge whose building is taller than the ray there. Facade `skip` (the
    // mirror the ray leaves from) is ignored. The ray stops mattering once it is above
    // the tallest roof.
    bool blocked(const Eigen::Vector3d &origin, const Eigen::Vector2d &d, double slope, double s_min,
                 double s_max, int skip = -1) const;

    // The crossing with the largest height deficit (roof above the ray) along the same
    // ray; the knife edge that dominates a diffraction. deficit_m <= 0 when unblocked.
    struct Obstruction {
        double deficit_m = 0.0;
        double s_m = 0.0;
        int facade = -1;
        int count = 0;  // crossings below a roof
    };
    Obstruction worst_obstruction(const Eigen::Vector3d &origin, const Eigen::Vector2d &d, double slope,
                                  double s_max, int skip = -1) const;

    // First facade crossed by a horizontal 2D ray within s_max, ignoring heights, among
    // facades taller than min_height_m and facing the ray (the ray arrives on their outer
    // side). Used to find which walls the antenna sees.
    RayHit first_facing(const Eigen::Vector2d &origin, const Eigen::Vector2d &d, double s_max,
                        double min_height_m, double beyond_s_m = 0.0) const;

    // True when the point lies inside a building footprint (odd crossings of its rings).
    bool inside_building(const Eigen::Vector2d &p) const;

    // Facades within radius_m of p (grid short-list, then exact distance), unique.
    void facades_near(const Eigen::Vector2d &p, double radius_m, std::vector<int> *out) const;

  private:
    template <class Fn>
    void walk_cells(const Eigen::Vector2d &origin, const Eigen::Vector2d &d, double s_max, Fn &&fn) const;

    std::vector<Building> buildings_;
    std::vector<Facade> facades_;
    double max_height_m_ = 0.0;
    double cell_m_ = 8.0;
    Eigen::Vector2d min_{0, 0};
    int nx_ = 0, ny_ = 0;
    std::vector<std::uint32_t> cell_start_;  // CSR layout: facades of cell c are
    std::vector<int> cell_items_;            // cell_items_[cell_start_[c] .. cell_start_[c+1])
};

// Signed crossing of ray o + s d with segment a..b: returns false when parallel or outside.
bool ray_segment(const Eigen::Vector2d &o, const Eigen::Vector2d &d, const Eigen::Vector2d &a,
                 const Eigen::Vector2d &b, double *s_out, double *w_out);

}  // namespace ut::sim
