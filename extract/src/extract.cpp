// The whole extraction: read, split, cast, write, summarise.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <future>
#include <memory>
#include <set>
#include <sstream>
#include <utility>
#include <sys/stat.h>
#include <unistd.h>

#include "urbantrench/extract/extract.hpp"

#include "gpkg_writer.hpp"
#include "height_map.hpp"
#include "parallel.hpp"
#include "report.hpp"
#include "urbantrench_tools/safe_output.hpp"

namespace ut {
namespace extract {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string num(double v) {
    std::ostringstream s;
    s.precision(10);
    s << v;
    return s.str();
}

std::string join(const std::vector<std::string> &v) {
    std::string out;
    for (size_t i = 0; i < v.size(); ++i) out += (i ? "," : "") + v[i];
    return out;
}

bool same_file(const std::string &a, const std::string &b) {
    struct stat sa, sb;
    if (::stat(a.c_str(), &sa) != 0 || ::stat(b.c_str(), &sb) != 0) return false;
    return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

}  // namespace

std::vector<InputFile> map_inputs(const LayerOptions &lo) {
    std::vector<InputFile> inputs;
    if (!lo.osm_path.empty()) {
        inputs.push_back({lo.osm_path, "osm"});
    } else {
        inputs.push_back({lo.roads_path, "roads"});
        if (!lo.citygml_path.empty())
            inputs.push_back({lo.citygml_path, "buildings"});
        else if (!lo.cityjson_path.empty())
            inputs.push_back({lo.cityjson_path, "buildings"});
        else
            inputs.push_back({lo.buildings_path, "buildings"});
    }
    for (const std::string *raster : {&lo.height_raster_path, &lo.dsm_path, &lo.dtm_path})
        if (!raster->empty()) inputs.push_back({*raster, "heights"});
    return inputs;
}

Summary run_extraction(const ExtractOptions &opt) {
    if (opt.output_path.empty()) throw Error("no output path given (-o FILE.gpkg)");
    // Before any work: a device, FIFO, socket or folder is not worth minutes of casting.
    const std::string refused = ut::io::check_output_path(opt.output_path, nullptr);
    if (!refused.empty()) throw Error(refused);
    if (!opt.report_path.empty()) {
        const std::string bad_report = ut::io::check_output_path(opt.report_path, nullptr);
        if (!bad_report.empty()) throw Error("--report: " + bad_report);
        if (same_file(opt.report_path, opt.output_path) || opt.report_path == opt.output_path)
            throw Error("--report names the map itself; choose another file");
    }
    if (!opt.height_map_path.empty()) {
        const std::string bad = ut::io::check_output_path(opt.height_map_path, nullptr);
        if (!bad.empty()) throw Error("--height-map: " + bad);
        if (same_file(opt.height_map_path, opt.output_path) || opt.height_map_path == opt.output_path ||
            opt.height_map_path == opt.report_path)
            throw Error("--height-map names another output; choose another file");
        if (!(opt.height_map_cell_m > 0.0)) throw Error("--height-map-cell-m must be > 0");
    }
    if (!opt.blob_path.empty()) {
        const std::string bad = ut::io::check_output_path(opt.blob_path, nullptr);
        if (!bad.empty()) throw Error("--blob: " + bad);
        if (same_file(opt.blob_path, opt.output_path) || opt.blob_path == opt.output_path ||
            opt.blob_path == opt.report_path || opt.blob_path == opt.height_map_path)
            throw Error("--blob names another output; choose another file");
    }
    for (const std::string *in :
         {&opt.layers.osm_path, &opt.layers.roads_path, &opt.layers.buildings_path, &opt.layers.citygml_path,
          &opt.layers.cityjson_path, &opt.layers.height_raster_path, &opt.layers.dsm_path, &opt.layers.dtm_path})
        if (!in->empty() && same_file(*in, opt.output_path))
            throw Error("the output '" + opt.output_path + "' is also an input; choose another output file");
    const Region *region = opt.layers.region ? &*opt.layers.region : nullptr;
    if (region && region->halo_m < opt.cast.max_distance_m)
        throw Error("the halo (" + num(region->halo_m) + " m) is shorter than the cast (" +
                    num(opt.cast.max_distance_m) + " m): casts near the edge would miss facades; use --halo-m >= " +
                    "--max-distance-m");
    HashCache cache;
    if (!opt.hash_cache_path.empty()) cache = read_hash_cache(opt.hash_cache_path);
    const HashCache *known_hashes = opt.hash_cache_path.empty() ? nullptr : &cache;
    const std::vector<InputFile> inputs = map_inputs(opt.layers);
    const int threads = resolve_threads(opt.cast.threads);
    // With threads to spare, the inputs are hashed (for ut_inputs) while they are read and
    // cast, not after.
    std::future<std::vector<InputRow>> hashing;
    if (threads > 1)
        hashing = std::async(std::launch::async, [&inputs, known_hashes] { return input_rows(inputs, known_hashes); });
    Summary sum;
    const bool bar = opt.progress && ::isatty(::fileno(stderr));
    if (bar) std::fprintf(stderr, "reading inputs...\n");
    auto t0 = std::chrono::steady_clock::now();
    LayerOptions layer_options = opt.layers;
    layer_options.threads = threads;
    LayerData data = read_layers(layer_options);
    sum.seconds_read = seconds_since(t0);
    sum.buildings = data.buildings.size();
    sum.roads = data.roads.size();
    sum.warnings = data.warnings;
    sum.pieces_merged = data.pieces_merged;
    sum.default_height_m = data.default_height_m;
    sum.metric_epsg = data.frame.epsg();
    for (const Building &b : data.buildings)
        ++sum.building_height_sources[height_source_name(b.height_source)];

    t0 = std::chrono::steady_clock::now();
    std::vector<Arc> arcs = split_roads(data.roads);
    std::vector<Arc> neighbours;  // a tile's arcs that a neighbour owns
    if (region) {
        // The tile keeps the arcs it owns; the others (read to split these where a run over
        // all the data splits them) belong to a neighbour.
        std::vector<Arc> owned;
        for (Arc &a : arcs)
            (region_owns_arc(*region, a, data.frame) ? owned : neighbours).push_back(std::move(a));
        sum.arcs_not_owned = neighbours.size();
        arcs = std::move(owned);
    }
    std::function<void(size_t, size_t)> progress;
    size_t last_drawn = 0;
    if (bar) {
        progress = [&last_drawn](size_t done, size_t total) {
            const size_t step = std::max<size_t>(1, total / 200);
            if (done != total && done - last_drawn < step) return;
            last_drawn = done;
            const int width = 40;
            const int filled = static_cast<int>(static_cast<double>(width) * static_cast<double>(done) /
                                                static_cast<double>(std::max<size_t>(1, total)));
            std::fprintf(stderr, "\rcasting [%-*.*s] %zu/%zu arcs", width, filled,
                         "########################################", done, total);
            if (done == total) std::fprintf(stderr, "\n");
            std::fflush(stderr);
        };
    }
    // With threads to spare (and arc ids known before the cast: no split on the profile), the
    // arcs go into the map while the others are still cast; the rest of the map follows.
    std::unique_ptr<MapWriter> writer;
    std::function<void(const ArcProfile &)> ready;
    if (threads > 1 && !opt.cast.split_on_profile) {
        writer = std::make_unique<MapWriter>(opt.output_path);
        ready = [&writer, &data](const ArcProfile &ap) { writer->add_arc(ap, data.frame); };
    }
    std::vector<ArcProfile> profiles = cast_arcs(arcs, data.buildings, opt.cast, &sum.cast, progress, ready);
    // Openings at the nodes; in a tile, a neighbour's arc that meets one of its arcs is cast
    // too (as a cross street only, not written), so that a node on the edge gets the
    // openings an untiled run gives it.
    std::vector<ArcProfile> cross_streets;
    if (opt.openings.enabled && !neighbours.empty()) {
        std::set<std::pair<long long, long long>> nodes;
        const auto key = [](const XY &p) { return std::make_pair(std::llround(p.x_m / 0.01), std::llround(p.y_m / 0.01)); };
        for (const Arc &a : arcs) nodes.insert(key(a.points.front())), nodes.insert(key(a.points.back()));
        std::vector<Arc> touching;
        for (const Arc &a : neighbours)
            if (nodes.count(key(a.points.front())) || nodes.count(key(a.points.back()))) touching.push_back(a);
        CastOptions quiet = opt.cast;
        quiet.split_on_profile = false;
        if (!touching.empty()) cross_streets = cast_arcs(touching, data.buildings, quiet);
    }
    find_openings(profiles, cross_streets, opt.openings);
    for (const ArcProfile &ap : profiles) sum.openings += ap.openings.size();
    sum.seconds_cast = seconds_since(t0);
    sum.arcs = profiles.size();
    for (const ArcProfile &ap : profiles) {
        sum.arc_length_km += ap.arc.length_m / 1000.0;
        if (ap.left.coverage >= 0.5 && ap.right.coverage >= 0.5) ++sum.arcs_both_sides_covered;
        ++sum.side_height_sources[height_source_name(ap.left.source)];
        ++sum.side_height_sources[height_source_name(ap.right.source)];
    }
    if (profiles.empty() && !region) throw Error("no arcs to write");

    std::map<std::string, std::string> meta;
    const LayerOptions &lo = opt.layers;
    meta["param.station_spacing_m"] = num(opt.cast.station_spacing_m);
    meta["param.max_distance_m"] = num(opt.cast.max_distance_m);
    meta["param.min_height_clearance_m"] = num(opt.cast.min_height_clearance_m);
    meta["param.split_on_profile"] = opt.cast.split_on_profile ? "1" : "0";
    meta["param.profile_threshold_m"] = num(opt.cast.profile_threshold_m);
    meta["param.profile_min_length_m"] = num(opt.cast.profile_min_length_m);
    meta["param.openings_rule"] = opt.openings.enabled
                                      ? "road graph: cross arcs at end nodes, their facade lines on the arc's"
                                      : "none (without --openings)";
    meta["param.opening_min_angle_deg"] = num(opt.openings.min_angle_deg);
    meta["param.openings"] = std::to_string(sum.openings);
    meta["param.storey_height_m"] = num(lo.storey_height_m);
    meta["param.default_height_m"] = num(data.default_height_m);
    meta["param.default_height_rule"] =
        std::isfinite(lo.default_height_m) ? "given" : "median of known heights";
    meta["param.fallback_height_m"] = num(lo.fallback_height_m);
    {
        std::string fillers;
        for (double v : data.unknown_height_values) fillers += (fillers.empty() ? "" : ",") + num(v);
        meta["param.unknown_height_values"] = fillers.empty() ? "none" : fillers;
        meta["param.filler_heights"] = std::to_string(data.filler_heights);
    }
    meta["param.merge_tolerance_m"] = num(lo.merge_tolerance_m);
    meta["param.pieces_merged"] = std::to_string(data.pieces_merged);
    meta["param.road_classes"] = join(lo.road_classes.empty() ? default_road_classes() : lo.road_classes);
    meta["param.skip_tunnels"] = lo.skip_tunnels ? "1" : "0";
    if (!lo.height_field.empty()) meta["param.height_field"] = lo.height_field;
    if (!lo.levels_field.empty()) meta["param.levels_field"] = lo.levels_field;
    if (!lo.road_class_field.empty()) meta["param.road_class_field"] = lo.road_class_field;
    meta["metric_crs_wkt"] = data.frame.wkt();
    meta["param.metric_crs_rule"] = lo.metric_epsg > 0 ? "given" : region ? "UTM zone of the region's centre"
                                                                         : "UTM zone of the roads' bulk";
    if (region) {
        // The keys utrench-merge checks: which part of the plane this map owns, how far it read.
        meta["param.region"] = region->name();
        meta["param.halo_m"] = num(region->halo_m);
        std::ostringstream bounds;
        bounds.precision(17);
        bounds << region->min_lon_deg << "," << region->min_lat_deg << "," << region->max_lon_deg << ","
               << region->max_lat_deg;
        meta["param.region_bounds_deg"] = bounds.str();
        meta["param.region_arcs"] = std::to_string(profiles.size());
    }
    meta["param.height_raster_heights"] = std::to_string(data.raster_heights);
    t0 = std::chrono::steady_clock::now();
    const std::vector<InputRow> rows = hashing.valid() ? hashing.get() : input_rows(inputs, known_hashes);
    // Every output is written in full under its temporary name before any is put in place,
    // so a failure (a full disk) leaves all the earlier ones as they were: the map, then
    // the blob made from it, the report and the height map, then the renames, the map last.
    if (!writer) {
        writer = std::make_unique<MapWriter>(opt.output_path);
        for (const ArcProfile &ap : profiles) writer->add_arc(ap, data.frame);
    }
    writer->finish_trench_map(profiles, data.frame, meta, rows, /*commit=*/false);
    ut::io::AtomicFile blob, report, height_map;
    if (!opt.blob_path.empty()) {
        try {
            stage_map_blob(writer->staged_path(), opt.blob_path, blob);
        } catch (const Error &e) {
            throw Error(std::string("cannot write the blob (no output replaced): ") + e.what());
        }
    }
    sum.seconds_write = seconds_since(t0);
    if (!opt.report_path.empty()) {
        std::string err = report.open(opt.report_path);
        if (err.empty()) {
            report.stream() << quality_report_json(opt, sum, data, profiles);
            err = report.finish_writing();
        }
        if (!err.empty()) throw Error("cannot write the report (no output replaced): " + err);
    }
    if (!opt.height_map_path.empty() && !data.buildings.empty())
        write_height_map(opt.height_map_path, data.buildings, data.frame, opt.height_map_cell_m, 4e8,
                         &height_map);
    for (ut::io::AtomicFile *f : {&blob, &report, &height_map}) {
        if (f->temp_path().empty()) continue;
        if (const std::string err = f->commit(); !err.empty())
            throw Error("cannot put " + f->target_path() + " in place (the map not replaced): " + err);
    }
    writer->commit();
    return sum;
}

}  // namespace extract
}  // namespace ut
