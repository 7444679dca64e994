#include "report.hpp"

#include <algorithm>
#include <cmath>

#include <nlohmann/json.hpp>

namespace ut {
namespace extract {

namespace {

using json = nlohmann::ordered_json;

// p10, median, p90 of v (linear between closest ranks); nulls when v is empty.
json quantiles(std::vector<double> v) {
    json j;
    if (v.empty()) {
        j["p10"] = j["median"] = j["p90"] = nullptr;
        return j;
    }
    std::sort(v.begin(), v.end());
    auto q = [&](double p) {
        const double k = p * static_cast<double>(v.size() - 1);
        const size_t lo = static_cast<size_t>(std::floor(k));
        const size_t hi = std::min(lo + 1, v.size() - 1);
        return v[lo] + (v[hi] - v[lo]) * (k - static_cast<double>(lo));
    };
    j["p10"] = q(0.1);
    j["median"] = q(0.5);
    j["p90"] = q(0.9);
    return j;
}

json counts(const std::map<std::string, long> &m) {
    json j = json::object();
    for (const auto &kv : m) j[kv.first] = kv.second;
    return j;
}

}  // namespace

std::string quality_report_json(const ExtractOptions &opt, const Summary &sum, const LayerData &data,
                                const std::vector<ArcProfile> &profiles) {
    json r;
    r["map"] = opt.output_path;
    r["inputs"] = {{"buildings_driver", data.buildings_driver}, {"roads_driver", data.roads_driver}};
    r["buildings"] = {{"count", sum.buildings},
                      {"height_sources", counts(sum.building_height_sources)},
                      {"unknown_height_values_m", data.unknown_height_values},
                      {"filler_heights_read_as_unknown", data.filler_heights},
                      {"heights_from_the_height_raster", data.raster_heights},
                      {"default_height_m", sum.default_height_m},
                      {"default_height_rule",
                       std::isfinite(opt.layers.default_height_m) ? "given" : "median of known heights"}};
    long open = 0, default_sides = 0, disagree = 0, disagree_w = 0, disagree_h = 0, arcs_with_default = 0;
    std::vector<double> coverage, width, height, w_spread, h_spread, ridge, ridge_above;
    const double threshold = opt.cast.profile_threshold_m;
    for (const ArcProfile &ap : profiles) {
        bool arc_default = false;
        for (const SideProfile *s : {&ap.left, &ap.right}) {
            coverage.push_back(s->coverage);
            if (s->hits == 0) {
                ++open;
                continue;
            }
            if (s->source == HeightSource::default_height) ++default_sides, arc_default = true;
            width.push_back(s->width_m);
            height.push_back(s->height_m);
            w_spread.push_back(s->width_spread_m);
            h_spread.push_back(s->height_spread_m);
            if (std::isfinite(s->ridge_m))
                ridge.push_back(s->ridge_m), ridge_above.push_back(s->ridge_m - s->height_m);
            const bool dw = s->width_spread_m > threshold, dh = s->height_spread_m > threshold;
            disagree_w += dw;
            disagree_h += dh;
            disagree += dw || dh;
        }
        arcs_with_default += arc_default;
    }
    const double sides = 2.0 * static_cast<double>(profiles.size());
    const double faced = sides - static_cast<double>(open);
    r["arcs"] = {
        {"count", sum.arcs},
        {"length_km", sum.arc_length_km},
        {"both_sides_covered", sum.arcs_both_sides_covered},
        {"both_sides_covered_fraction",
         sum.arcs ? static_cast<double>(sum.arcs_both_sides_covered) / static_cast<double>(sum.arcs) : 0.0},
        {"with_a_default_height_side", arcs_with_default}};
    r["sides"] = {
        {"count", static_cast<long>(sides)},
        {"open", open},
        {"height_sources", counts(sum.side_height_sources)},
        {"default_height", default_sides},
        {"coverage", quantiles(coverage)},
        {"width_m", quantiles(width)},
        {"height_m", quantiles(height)},
        {"width_spread_m", quantiles(w_spread)},
        {"height_spread_m", quantiles(h_spread)},
        {"disagreeing",
         {{"threshold_m", threshold},
          {"count", disagree},
          {"width", disagree_w},
          {"height", disagree_h},
          {"fraction_of_sides_with_facades", faced > 0 ? static_cast<double>(disagree) / faced : 0.0}}}};
    // 3D models only (the map's ridge_left_m / ridge_right_m, layout 1.3): a 2D map's report is
    // as before.
    if (!ridge.empty())
        r["sides"]["ridge"] = {{"count", static_cast<long>(ridge.size())},
                               {"ridge_m", quantiles(ridge)},
                               {"ridge_above_height_m", quantiles(ridge_above)}};
    r["warnings"] = counts(sum.warnings);
    return r.dump(2) + "\n";
}

}  // namespace extract
}  // namespace ut
