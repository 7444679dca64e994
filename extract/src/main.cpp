// utrench-extract: builds an UrbanTrench trench map (GeoPackage) from OSM or GIS layers.
#include <algorithm>
#include <cstdio>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string>
#include <sys/stat.h>
#include <unistd.h>
#include <vector>

#include "attributes.hpp"
#include "urbantrench/extract/extract.hpp"
#include "urbantrench_tools/cli.hpp"
#include "urbantrench_tools/safe_output.hpp"

#ifndef UT_SOFTWARE_VERSION
#define UT_SOFTWARE_VERSION "unknown"
#endif

namespace {

constexpr int kExitOk = 0;
constexpr int kExitInput = 1;  // a fatal problem with the inputs or the output
constexpr int kExitUsage = 2;  // bad command line

const char *kUsageHint = "(see utrench-extract --help)\n";
const char *kUsage =
    "usage: utrench-extract (--osm FILE.osm.pbf | --roads PATH[:LAYER] --buildings PATH[:LAYER]) -o MAP.gpkg "
    "[options]\n"
    "\n"
    "Inputs (any vector source GDAL reads: GPKG, Shapefile, GeoJSON, FlatGeobuf, a folder of MVT tiles, "
    "OSM):\n"
    "  --osm FILE               OSM PBF/XML: roads from drivable highway values, buildings and "
    "building:parts\n"
    "  --roads PATH[:LAYER]     road lines (default layer: the only one, or transportation/roads/lines)\n"
    "  --buildings PATH[:LAYER] building footprints (default layer: the only one, or building/buildings)\n"
    "  --citygml FILE           buildings from a CityGML (1.0/2.0, LoD1/LoD2) model instead: a footprint\n"
    "                           per building and building part, the height of each wall, source citygml\n"
    "  --citygml-batch N        stream the CityGML file N top-level members at a time (default 64;\n"
    "                           0: the whole file at once); the map does not depend on it\n"
    "  --cityjson FILE          buildings from a CityJSON (1.0/1.1/2.0) model or CityJSONSeq (.jsonl,\n"
    "                           read a feature at a time) instead, the same way, source cityjson\n"
    "                           (the highest LoD up to 2.x of each object)\n"
    "  --height-raster FILE     facade heights from an nDSM (any GDAL raster): the median of samples\n"
    "                           1 m inside each wall, every 2 m; source raster (not for 3D models)\n"
    "  --dsm FILE --dtm FILE    the same from a surface model and its terrain model (DSM - DTM)\n"
    "  --model-srs CRS          the 3D model's CRS when the file names none (e.g. EPSG:25833)\n"
    "  --height-field NAME      numeric height (default: height, render_height)\n"
    "  --min-height-field NAME  facade bottom height (default: min_height, render_min_height)\n"
    "  --levels-field NAME      storey count (default: building:levels, levels)\n"
    "  --road-class-field NAME  road class (default: highway, class, fclass; none: keep every line)\n"
    "  --name-field NAME        street name (default: name)\n"
    "  --road-classes A,B,...   road classes kept (default: the drivable OSM/OpenMapTiles classes)\n"
    "  --keep-tunnels           keep tunnel roads (default: skipped, no facades underground)\n"
    "Heights:\n"
    "  --storey-height-m X      height per storey for levels (default 3)\n"
    "  --unknown-height-values A,B  heights meaning \"unknown\" (a source's filler), read as none\n"
    "                           (default: 3.66 for a render_height field, OpenMapTiles' filler;\n"
    "                           none: every height is a measurement)\n"
    "  --default-height-m X     height of buildings without one (default: median known height, else 10)\n"
    "  --merge-pieces auto|always|never  merge touching tile pieces of one building (auto: MVT only)\n"
    "  --merge-tolerance-m X    gap closed when merging pieces (default 0.5)\n"
    "Casting:\n"
    "  --station-spacing-m X    distance between stations along an arc (default 5)\n"
    "  --max-distance-m X       cast length each side, width of an open side (default 50)\n"
    "  --split-on-profile       also split arcs where width or height changes clearly\n"
    "  --profile-threshold-m X  change that counts as clear (default 4)\n"
    "  --profile-min-length-m X minimum length of a changed stretch (default 20)\n"
    "  --openings               write ut_openings: where a side opens onto a cross street at a\n"
    "                           node, which the SDK then classifies with (off by default)\n"
    "  --opening-min-angle-deg X  a street meeting at less than this is a continuation (default 30)\n"
    "  --threads N              worker threads (default: hardware); output does not depend on it\n"
    "Tiles of a larger map (extract/README.md, docs/scale.md):\n"
    "  --tile Z/X/Y             only the arcs whose midpoint lies in this web-mercator XYZ tile\n"
    "  --bbox W,S,E,N           only the arcs whose midpoint lies in [W,E) x [S,N) (WGS84 degrees)\n"
    "  --halo-m X               read buildings this far around the owned arcs (default 50, at least\n"
    "                           --max-distance-m); roads: every road that can share a node with them\n"
    "  --metric-epsg N          the metric CRS (default: the UTM zone of the roads, with a tile: of\n"
    "                           the tile's centre); arc ids are computed in it, so tiles must share it\n"
    "  --survey                 read the inputs (within --tile/--bbox if given), print as JSON the\n"
    "                           metric CRS, default height and extent a run would use; no map\n"
    "  --hash-cache FILE.json   with --survey: write the inputs' SHA-256 there; else: take them from\n"
    "                           there (while size and mtime match) instead of hashing every input\n"
    "Output:\n"
    "  -o, --output FILE.gpkg   the trench map; written to a temp file, then renamed (a symlink to a\n"
    "                           file: its target is replaced; a device, FIFO or folder: refused)\n"
    "  --blob FILE.utb          the map also as a UTB blob for firmware (docs/map-blob.md), written\n"
    "                           atomically after the map (utrench-map-blob converts an existing map)\n"
    "  --report FILE.json      the map's quality report: heights by source, coverage, open and\n"
    "                           default sides, width/height spreads, sides that disagree with themselves\n"
    "  --height-map FILE.tif   the building heights used (band 1, m) and the facade cells (band 2)\n"
    "                           as a GeoTIFF in the map's metric CRS\n"
    "  --height-map-cell-m X    its cell size (default 1)\n"
    "  -q, --quiet              no progress bar and no summary\n"
    "  --version, -h/--help\n";

bool path_exists(const std::string &p) {
    struct stat st;
    return ::stat(p.c_str(), &st) == 0;
}

using ut::cli::UsageError;  // guarded_main prints it, then kUsageHint, and exits kExitUsage

void print_summary(const ut::extract::Summary &s, const ut::extract::ExtractOptions &opt) {
    std::fprintf(stderr, "utrench-extract: wrote %s\n", opt.output_path.c_str());
    std::fprintf(stderr, "  metric CRS       EPSG:%d\n", s.metric_epsg);
    std::fprintf(stderr, "  roads            %zu lines -> %zu arcs, %.2f km\n", s.roads, s.arcs,
                 s.arc_length_km);
    std::fprintf(stderr, "  openings         %zu (sides that open onto a cross street at a node)\n", s.openings);
    if (opt.layers.region)
        std::fprintf(stderr, "  region           %s: %zu arcs owned, %zu read for their neighbours\n",
                     opt.layers.region->name().c_str(), s.arcs, s.arcs_not_owned);
    std::fprintf(stderr,
                 "  buildings        %zu footprints (%ld tile pieces merged), default height %.1f m\n",
                 s.buildings, s.pieces_merged, s.default_height_m);
    std::fprintf(stderr, "  building heights");
    for (const auto &kv : s.building_height_sources)
        std::fprintf(stderr, " %s=%ld", kv.first.c_str(), kv.second);
    std::fprintf(stderr, "\n  side heights    ");
    for (const auto &kv : s.side_height_sources) std::fprintf(stderr, " %s=%ld", kv.first.c_str(), kv.second);
    std::fprintf(
        stderr, "\n  both sides covered (>= 0.5): %zu of %zu arcs (%.1f%%)\n", s.arcs_both_sides_covered,
        s.arcs,
        s.arcs ? 100.0 * static_cast<double>(s.arcs_both_sides_covered) / static_cast<double>(s.arcs) : 0.0);
    std::fprintf(stderr, "  stations         %ld (%ld inside a footprint, not cast), %ld casts, %ld hits\n",
                 s.cast.stations, s.cast.stations_inside, s.cast.casts, s.cast.hits);
    if (!s.warnings.empty()) {
        std::fprintf(stderr, "  skipped/odd features:\n");
        for (const auto &kv : s.warnings) std::fprintf(stderr, "    %6ld  %s\n", kv.second, kv.first.c_str());
    }
    std::fprintf(stderr, "  time             read %.2f s, cast %.2f s, write %.2f s\n", s.seconds_read,
                 s.seconds_cast, s.seconds_write);
}

// What a tiled run needs to agree on before its tiles start (scripts/extract-tiles).
std::string survey_json(const ut::extract::LayerData &data) {
    double min_lon = 180, min_lat = 90, max_lon = -180, max_lat = -90;
    size_t vertices = 0;
    for (const ut::extract::Road &r : data.roads)
        for (const ut::extract::XY &p : r.points) {
            double lon = 0, lat = 0;
            data.frame.to_lonlat(p, lon, lat);
            min_lon = std::min(min_lon, lon);
            min_lat = std::min(min_lat, lat);
            max_lon = std::max(max_lon, lon);
            max_lat = std::max(max_lat, lat);
            ++vertices;
        }
    char buf[512];
    std::string out = "{\n";
    std::snprintf(buf, sizeof buf, "  \"metric_epsg\": %d,\n  \"default_height_m\": %.17g,\n", data.frame.epsg(),
                  data.default_height_m);
    out += buf;
    std::snprintf(buf, sizeof buf, "  \"roads\": %zu,\n  \"road_vertices\": %zu,\n  \"buildings\": %zu,\n",
                  data.roads.size(), vertices, data.buildings.size());
    out += buf;
    if (vertices > 0)
        std::snprintf(buf, sizeof buf, "  \"roads_extent_deg\": [%.17g, %.17g, %.17g, %.17g]\n", min_lon, min_lat,
                      max_lon, max_lat);
    else
        std::snprintf(buf, sizeof buf, "  \"roads_extent_deg\": null\n");
    out += buf;
    return out + "}\n";
}

int run(int argc, char **argv) {
    ut::extract::ExtractOptions opt;
    bool quiet = false, survey = false;
    std::string tile_arg, bbox_arg;
    double halo_m = -1.0;
    std::string roads_arg, buildings_arg;
    ut::cli::Args args(argc, argv);
    // The option's number where ok(x) holds; otherwise (also missing or not a number) msg.
    auto number_if = [&args](const std::string &msg, auto ok) {
        const double x = args.number(msg);
        if (!ok(x)) throw UsageError{msg};
        return x;
    };
    auto positive = [](double x) { return x > 0; };
    auto whole = [](double lo, double hi) {
        return [=](double x) { return x >= lo && x <= hi && x == std::floor(x); };
    };
    while (args.next()) {
        const std::string a = args.option();
        if (a == "-h" || a == "--help") {
            std::fputs(kUsage, stdout);
            return kExitOk;
        } else if (a == "--version") {
            std::printf("utrench-extract %s\n", UT_SOFTWARE_VERSION);
            return kExitOk;
        } else if (a == "--osm") {
            opt.layers.osm_path = args.value("--osm needs a file");
        } else if (a == "--roads") {
            roads_arg = args.value("--roads needs PATH[:LAYER]");
        } else if (a == "--buildings") {
            buildings_arg = args.value("--buildings needs PATH[:LAYER]");
        } else if (a == "--citygml") {
            opt.layers.citygml_path = args.value("--citygml needs a CityGML file");
        } else if (a == "--citygml-batch") {
            opt.layers.citygml_batch_objects =
                static_cast<size_t>(number_if("--citygml-batch needs a whole number >= 0", whole(0, 1e9)));
        } else if (a == "--cityjson") {
            opt.layers.cityjson_path = args.value("--cityjson needs a CityJSON file");
        } else if (a == "--height-raster" || a == "--dsm" || a == "--dtm") {
            (a == "--height-raster" ? opt.layers.height_raster_path
                                    : a == "--dsm" ? opt.layers.dsm_path : opt.layers.dtm_path) =
                args.value(a + " needs a raster file");
        } else if (a == "--model-srs" || a == "--citygml-srs") {
            opt.layers.model_srs = args.value(a + " needs a CRS (e.g. EPSG:25833)");
        } else if (a == "--height-map") {
            opt.height_map_path = args.value("--height-map needs a file name (GeoTIFF)");
        } else if (a == "--height-map-cell-m") {
            opt.height_map_cell_m = number_if("--height-map-cell-m needs a number > 0", positive);
        } else if (a == "--blob") {
            opt.blob_path = args.value("--blob needs a file name (.utb)");
        } else if (a == "--report") {
            opt.report_path = args.value("--report needs a file name (JSON)");
        } else if (a == "-o" || a == "--output") {
            opt.output_path = args.value("-o needs a file name");
        } else if (a == "--height-field" || a == "--min-height-field" || a == "--levels-field" ||
                   a == "--road-class-field" || a == "--name-field") {
            const std::string v = args.value(a + " needs a field name");
            if (v.empty()) throw UsageError{a + " needs a field name"};
            if (a == "--height-field") opt.layers.height_field = v;
            if (a == "--min-height-field") opt.layers.min_height_field = v;
            if (a == "--levels-field") opt.layers.levels_field = v;
            if (a == "--road-class-field") opt.layers.road_class_field = v;
            if (a == "--name-field") opt.layers.name_field = v;
        } else if (a == "--road-classes") {
            opt.layers.road_classes =
                ut::extract::parse_road_classes(args.value("--road-classes needs a comma-separated list"));
            if (opt.layers.road_classes.empty()) throw UsageError{"--road-classes: empty list"};
        } else if (a == "--keep-tunnels") {
            opt.layers.skip_tunnels = false;
        } else if (a == "--storey-height-m") {
            opt.layers.storey_height_m = number_if("--storey-height-m needs a number > 0", positive);
        } else if (a == "--unknown-height-values") {
            const std::string msg = "--unknown-height-values needs heights like 3.66,4 (metres) or none";
            std::vector<double> fillers;
            if (!ut::extract::parse_unknown_height_values(args.value(msg), fillers)) throw UsageError{msg};
            opt.layers.unknown_height_values = fillers;
        } else if (a == "--default-height-m") {
            opt.layers.default_height_m = number_if("--default-height-m needs a number > 0", positive);
        } else if (a == "--merge-tolerance-m") {
            opt.layers.merge_tolerance_m =
                number_if("--merge-tolerance-m needs a number >= 0", [](double x) { return x >= 0; });
        } else if (a == "--merge-pieces") {
            const std::string msg = "--merge-pieces needs auto, always or never";
            const std::string m = args.value(msg);
            if (m == "auto")
                opt.layers.merge_pieces = ut::extract::LayerOptions::Merge::automatic;
            else if (m == "always")
                opt.layers.merge_pieces = ut::extract::LayerOptions::Merge::always;
            else if (m == "never")
                opt.layers.merge_pieces = ut::extract::LayerOptions::Merge::never;
            else
                throw UsageError{msg};
        } else if (a == "--station-spacing-m") {
            opt.cast.station_spacing_m = number_if("--station-spacing-m needs a number > 0", positive);
        } else if (a == "--max-distance-m") {
            opt.cast.max_distance_m = number_if("--max-distance-m needs a number > 0", positive);
        } else if (a == "--split-on-profile") {
            opt.cast.split_on_profile = true;
        } else if (a == "--openings") {
            opt.openings.enabled = true;
        } else if (a == "--no-openings") {
            opt.openings.enabled = false;
        } else if (a == "--opening-min-angle-deg") {
            opt.openings.min_angle_deg = number_if("--opening-min-angle-deg needs a number in (0, 90]",
                                                   [](double x) { return x > 0 && x <= 90; });
        } else if (a == "--profile-threshold-m") {
            opt.cast.profile_threshold_m = number_if("--profile-threshold-m needs a number > 0", positive);
        } else if (a == "--profile-min-length-m") {
            opt.cast.profile_min_length_m = number_if("--profile-min-length-m needs a number > 0", positive);
        } else if (a == "--threads") {
            opt.cast.threads =
                static_cast<int>(number_if("--threads needs a whole number >= 1", whole(1, 1024)));
        } else if (a == "--tile" || a == "--bbox") {
            (a == "--tile" ? tile_arg : bbox_arg) =
                args.value(a + (a == "--tile" ? " needs Z/X/Y" : " needs W,S,E,N in degrees"));
        } else if (a == "--halo-m") {
            halo_m = number_if("--halo-m needs a number >= 0", [](double x) { return x >= 0; });
        } else if (a == "--metric-epsg") {
            opt.layers.metric_epsg = static_cast<int>(
                number_if("--metric-epsg needs an EPSG code (a whole number)", whole(1, 999999)));
        } else if (a == "--survey") {
            survey = true;
        } else if (a == "--hash-cache") {
            opt.hash_cache_path = args.value("--hash-cache needs a file (JSON)");
        } else if (a == "-q" || a == "--quiet") {
            quiet = true;
        } else {
            throw UsageError{"unknown argument '" + a + "'"};
        }
    }
    if (!tile_arg.empty() && !bbox_arg.empty()) throw UsageError{"give --tile or --bbox, not both"};
    if (!tile_arg.empty() || !bbox_arg.empty()) {
        ut::extract::Region region;
        std::string why;
        if (!(tile_arg.empty() ? ut::extract::parse_bbox(bbox_arg, region, &why)
                               : ut::extract::parse_tile(tile_arg, region, &why)))
            throw UsageError{why};
        region.halo_m = halo_m >= 0 ? halo_m : std::max(50.0, opt.cast.max_distance_m);
        opt.layers.region = region;
    } else if (halo_m >= 0) {
        throw UsageError{"--halo-m goes with --tile or --bbox"};
    }
    if (opt.output_path.empty() && !survey) throw UsageError{"no output given (-o MAP.gpkg)"};
    if (!opt.layers.height_raster_path.empty() && (!opt.layers.dsm_path.empty() || !opt.layers.dtm_path.empty()))
        throw UsageError{"give --height-raster (an nDSM) or --dsm with --dtm, not both"};
    if (opt.layers.dsm_path.empty() != opt.layers.dtm_path.empty())
        throw UsageError{"--dsm and --dtm go together (or give an nDSM with --height-raster)"};
    const int building_sources =
        !buildings_arg.empty() + !opt.layers.citygml_path.empty() + !opt.layers.cityjson_path.empty();
    if (building_sources > 1) throw UsageError{"give one of --buildings, --citygml and --cityjson"};
    if (opt.layers.osm_path.empty() && (roads_arg.empty() || building_sources == 0))
        throw UsageError{"give --osm FILE, or --roads and --buildings (or --citygml, --cityjson)"};
    if (!opt.layers.osm_path.empty() && (!roads_arg.empty() || building_sources > 0))
        throw UsageError{"give either --osm or --roads with a buildings input, not both"};
    if (!roads_arg.empty())
        ut::extract::split_path_layer(roads_arg, opt.layers.roads_path, opt.layers.roads_layer);
    if (!buildings_arg.empty())
        ut::extract::split_path_layer(buildings_arg, opt.layers.buildings_path, opt.layers.buildings_layer);
    opt.progress = !quiet;

    try {
        if (survey) {
            ut::extract::LayerOptions layers = opt.layers;
            layers.threads = opt.cast.threads;
            const std::string json = survey_json(ut::extract::read_layers(layers));
            if (!opt.hash_cache_path.empty())
                ut::extract::write_hash_cache(opt.hash_cache_path, ut::extract::map_inputs(opt.layers));
            std::fputs(json.c_str(), stdout);
            return kExitOk;
        }
        const ut::extract::Summary s = ut::extract::run_extraction(opt);
        if (!quiet) print_summary(s, opt);
        return kExitOk;
    } catch (const std::exception &e) {
        std::fprintf(stderr, "utrench-extract: error: %s\nutrench-extract: no map written", e.what());
        if (path_exists(opt.output_path))
            std::fprintf(stderr, " ('%s' left as it was)", opt.output_path.c_str());
        std::fprintf(stderr, "\n");
        return kExitInput;
    } catch (...) {
        std::fprintf(stderr, "utrench-extract: error: unexpected failure; no map written\n");
        return kExitInput;
    }
}

}  // namespace

int main(int argc, char **argv) {
    // SIGINT exits 130, SIGTERM 143, after removing the temp map of the write phase (the
    // cleanup guarded_main installs); a bad command line exits kExitUsage.
    return ut::cli::guarded_main("utrench-extract", kUsageHint, kExitUsage, argc, argv, run);
}
