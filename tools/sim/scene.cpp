#include "scene.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ut::sim {

namespace {

double cross2(const Eigen::Vector2d &a, const Eigen::Vector2d &b) {
    return a.x() * b.y() - a.y() * b.x();
}

double signed_area_m2(const std::vector<Eigen::Vector2d> &ring) {
    double sum = 0.0;
    for (size_t i = 0; i < ring.size(); ++i) sum += cross2(ring[i], ring[(i + 1) % ring.size()]);
    return 0.5 * sum;
}

}  // namespace

bool ray_segment(const Eigen::Vector2d &o, const Eigen::Vector2d &d, const Eigen::Vector2d &a,
                 const Eigen::Vector2d &b, double *s_out, double *w_out) {
    const Eigen::Vector2d e = b - a;
    const double den = cross2(d, e);
    if (std::abs(den) < 1e-14) return false;
    const Eigen::Vector2d ao = a - o;
    const double s = cross2(ao, e) / den;
    const double w = cross2(ao, d) / den;
    if (w < 0.0 || w > 1.0) return false;
    *s_out = s;
    *w_out = w;
    return true;
}

Scene::Scene(std::vector<Building> buildings, double cell_m)
    : buildings_(std::move(buildings)), cell_m_(cell_m) {
    Eigen::Vector2d lo(std::numeric_limits<double>::max(), std::numeric_limits<double>::max());
    Eigen::Vector2d hi = -lo;
    for (size_t bi = 0; bi < buildings_.size(); ++bi) {
        const Building &b = buildings_[bi];
        if (!(b.height_m > 0.0)) continue;
        max_height_m_ = std::max(max_height_m_, b.height_m);
        // Which side is outside depends on the ring's own turn sense and on whether it is
        // the outer ring or a courtyard: the material is left of a CCW outer ring, right
        // of a CCW hole.
        for (size_t ri = 0; ri < b.rings.size(); ++ri) {
            const auto &ring = b.rings[ri];
            if (ring.size() < 3) continue;
            const double area = signed_area_m2(ring);
            if (area == 0.0) continue;
            const bool material_left = (area > 0.0) == (ri == 0);
            for (size_t i = 0; i < ring.size(); ++i) {
                Facade f;
                f.a = ring[i];
                f.b = ring[(i + 1) % ring.size()];
                f.length_m = (f.b - f.a).norm();
                if (f.length_m < 1e-6) continue;
                f.dir = (f.b - f.a) / f.length_m;
                const Eigen::Vector2d left(-f.dir.y(), f.dir.x());
                f.normal = material_left ? Eigen::Vector2d(-left) : left;
                f.height_m = b.height_m;
                f.building = static_cast<int>(bi);
                facades_.push_back(f);
                lo = lo.cwiseMin(f.a).cwiseMin(f.b);
                hi = hi.cwiseMax(f.a).cwiseMax(f.b);
            }
        }
    }
    if (facades_.empty()) return;
    min_ = lo - Eigen::Vector2d(cell_m_, cell_m_);
    nx_ = static_cast<int>(std::ceil((hi.x() - min_.x()) / cell_m_)) + 2;
    ny_ = static_cast<int>(std::ceil((hi.y() - min_.y()) / cell_m_)) + 2;
    // Two passes (count, fill) give a compact cell list without per-cell vectors.
    std::vector<std::uint32_t> count(static_cast<size_t>(nx_) * ny_ + 1, 0);
    auto insert_all = [&](bool fill) {
        for (size_t fi = 0; fi < facades_.size(); ++fi) {
            const Facade &f = facades_[fi];
            walk_cells(f.a, f.dir, f.length_m, [&](size_t cell, double, double) {
                if (fill)
                    cell_items_[cell_start_[cell] + count[cell]++] = static_cast<int>(fi);
                else
                    ++count[cell];
                return true;
            });
        }
    };
    insert_all(false);
    cell_start_.assign(count.size(), 0);
    for (size_t c = 1; c < count.size(); ++c) cell_start_[c] = cell_start_[c - 1] + count[c - 1];
    cell_items_.assign(cell_start_.back(), -1);
    std::fill(count.begin(), count.end(), 0);
    insert_all(true);
}

// Amanatides-Woo traversal of the cells a 2D ray crosses, with the ray's distance
// interval inside each cell; fn returns false to stop.
template <class Fn>
void Scene::walk_cells(const Eigen::Vector2d &origin, const Eigen::Vector2d &d, double s_max, Fn &&fn) const {
    if (nx_ == 0 || !(s_max > 0.0)) return;
    const Eigen::Vector2d max(min_.x() + nx_ * cell_m_, min_.y() + ny_ * cell_m_);
    // Clip the ray to the grid box.
    double t0 = 0.0, t1 = s_max;
    for (int k = 0; k < 2; ++k) {
        if (std::abs(d[k]) < 1e-15) {
            if (origin[k] < min_[k] || origin[k] >= max[k]) return;
            continue;
        }
        double ta = (min_[k] - origin[k]) / d[k];
        double tb = (max[k] - origin[k]) / d[k];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
    }
    if (t0 > t1) return;
    const Eigen::Vector2d p = origin + d * t0;
    int ix = std::clamp(static_cast<int>(std::floor((p.x() - min_.x()) / cell_m_)), 0, nx_ - 1);
    int iy = std::clamp(static_cast<int>(std::floor((p.y() - min_.y()) / cell_m_)), 0, ny_ - 1);
    const int step_x = d.x() > 0 ? 1 : -1;
    const int step_y = d.y() > 0 ? 1 : -1;
    const double inf = std::numeric_limits<double>::infinity();
    const double dt_x = std::abs(d.x()) > 1e-15 ? cell_m_ / std::abs(d.x()) : inf;
    const double dt_y = std::abs(d.y()) > 1e-15 ? cell_m_ / std::abs(d.y()) : inf;
    auto next_boundary = [&](int i, int step, double lo_k, double o_k, double d_k) {
        if (std::abs(d_k) <= 1e-15) return inf;
        const double edge = lo_k + (i + (step > 0 ? 1 : 0)) * cell_m_;
        return (edge - o_k) / d_k;
    };
    double tx = next_boundary(ix, step_x, min_.x(), origin.x(), d.x());
    double ty = next_boundary(iy, step_y, min_.y(), origin.y(), d.y());
    double t = t0;
    for (;;) {
        const double t_exit = std::min({tx, ty, t1});
        if (!fn(static_cast<size_t>(iy) * nx_ + ix, t, t_exit)) return;
        if (t_exit >= t1) return;
        t = t_exit;
        if (tx < ty) {
            ix += step_x;
            tx += dt_x;
        } else {
            iy += step_y;
            ty += dt_y;
        }
        if (ix < 0 || iy < 0 || ix >= nx_ || iy >= ny_) return;
    }
}

bool Scene::blocked(const Eigen::Vector3d &origin, const Eigen::Vector2d &d, double slope, double s_min,
                    double s_max, int skip) const {
    if (facades_.empty()) return false;
    const double climb = max_height_m_ - origin.z();
    if (climb <= 0.0) return false;
    if (slope > 0.0) s_max = std::min(s_max, climb / slope);
    const Eigen::Vector2d o = origin.head<2>();
    bool hit = false;
    walk_cells(o, d, s_max, [&](size_t cell, double, double) {
        for (std::uint32_t k = cell_start_[cell]; k < cell_start_[cell + 1]; ++k) {
            const int fi = cell_items_[k];
            if (fi == skip) continue;
            const Facade &f = facades_[fi];
            if (f.height_m <= origin.z() + slope * std::max(s_min, 0.0)) continue;
            double s, w;
            if (!ray_segment(o, d, f.a, f.b, &s, &w)) continue;
            if (s <= s_min || s > s_max) continue;
            if (origin.z() + slope * s < f.height_m) {
                hit = true;
                return false;
            }
        }
        return true;
    });
    return hit;
}

Scene::Obstruction Scene::worst_obstruction(const Eigen::Vector3d &origin, const Eigen::Vector2d &d,
                                            double slope, double s_max, int skip) const {
    Obstruction worst;
    if (facades_.empty()) return worst;
    const double climb = max_height_m_ - origin.z();
    if (climb <= 0.0) return worst;
    if (slope > 0.0) s_max = std::min(s_max, climb / slope);
    const Eigen::Vector2d o = origin.head<2>();
    walk_cells(o, d, s_max, [&](size_t cell, double, double) {
        for (std::uint32_t k = cell_start_[cell]; k < cell_start_[cell + 1]; ++k) {
            const int fi = cell_items_[k];
            if (fi == skip) continue;
            const Facade &f = facades_[fi];
            double s, w;
            if (!ray_segment(o, d, f.a, f.b, &s, &w)) continue;
            if (s <= 1e-9 || s > s_max) continue;
            const double deficit = f.height_m - (origin.z() + slope * s);
            if (deficit <= 0.0) continue;
            // A facade spanning two cells is seen twice; count crossings by facade entry side.
            if (d.dot(f.normal) < 0.0) ++worst.count;
            if (deficit > worst.deficit_m) {
                worst.deficit_m = deficit;
                worst.s_m = s;
                worst.facade = fi;
            }
        }
        return true;
    });
    return worst;
}

RayHit Scene::first_facing(const Eigen::Vector2d &origin, const Eigen::Vector2d &d, double s_max,
                           double min_height_m, double beyond_s_m) const {
    RayHit best;
    best.s_m = std::numeric_limits<double>::infinity();
    walk_cells(origin, d, s_max, [&](size_t cell, double s_enter, double) {
        if (s_enter > best.s_m) return false;
        for (std::uint32_t k = cell_start_[cell]; k < cell_start_[cell + 1]; ++k) {
            const int fi = cell_items_[k];
            const Facade &f = facades_[fi];
            if (f.height_m <= min_height_m) continue;
            if (d.dot(f.normal) >= 0.0) continue;
            double s, w;
            if (!ray_segment(origin, d, f.a, f.b, &s, &w)) continue;
            if (s <= beyond_s_m || s > s_max || s >= best.s_m) continue;
            best.hit = true;
            best.s_m = s;
            best.facade = fi;
        }
        return true;
    });
    return best;
}

bool Scene::inside_building(const Eigen::Vector2d &p) const {
    // Cast toward +x and count crossings per building (parity over all its rings).
    if (facades_.empty()) return false;
    std::vector<int> parity_buildings;
    const Eigen::Vector2d d(1.0, 0.0);
    walk_cells(p, d, 1e7, [&](size_t cell, double, double) {
        for (std::uint32_t k = cell_start_[cell]; k < cell_start_[cell + 1]; ++k) {
            const Facade &f = facades_[cell_items_[k]];
            // Half-open rule on y so a vertex shared by two edges counts once.
            const bool straddles = (f.a.y() > p.y()) != (f.b.y() > p.y());
            if (!straddles) continue;
            const double x = f.a.x() + (p.y() - f.a.y()) / (f.b.y() - f.a.y()) * (f.b.x() - f.a.x());
            if (x <= p.x()) continue;
            // Only count an edge in the cell that holds its crossing, or it is counted twice.
            const double cx = min_.x() + static_cast<double>(cell % static_cast<size_t>(nx_)) * cell_m_;
            if (x < cx || x >= cx + cell_m_) continue;
            parity_buildings.push_back(f.building);
        }
        return true;
    });
    std::sort(parity_buildings.begin(), parity_buildings.end());
    for (size_t i = 0; i < parity_buildings.size();) {
        size_t j = i;
        while (j < parity_buildings.size() && parity_buildings[j] == parity_buildings[i]) ++j;
        if ((j - i) % 2 == 1) return true;
        i = j;
    }
    return false;
}

void Scene::facades_near(const Eigen::Vector2d &p, double radius_m, std::vector<int> *out) const {
    out->clear();
    if (facades_.empty()) return;
    const int x0 = std::max(0, static_cast<int>(std::floor((p.x() - radius_m - min_.x()) / cell_m_)));
    const int x1 = std::min(nx_ - 1, static_cast<int>(std::floor((p.x() + radius_m - min_.x()) / cell_m_)));
    const int y0 = std::max(0, static_cast<int>(std::floor((p.y() - radius_m - min_.y()) / cell_m_)));
    const int y1 = std::min(ny_ - 1, static_cast<int>(std::floor((p.y() + radius_m - min_.y()) / cell_m_)));
    for (int iy = y0; iy <= y1; ++iy)
        for (int ix = x0; ix <= x1; ++ix) {
            const size_t cell = static_cast<size_t>(iy) * nx_ + ix;
            for (std::uint32_t k = cell_start_[cell]; k < cell_start_[cell + 1]; ++k) {
                const int fi = cell_items_[k];
                const Facade &f = facades_[fi];
                const double w = std::clamp((p - f.a).dot(f.dir), 0.0, f.length_m);
                if ((f.a + f.dir * w - p).norm() <= radius_m) out->push_back(fi);
            }
        }
    std::sort(out->begin(), out->end());
    out->erase(std::unique(out->begin(), out->end()), out->end());
}

}  // namespace ut::sim
