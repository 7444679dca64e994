// UrbanTrench extractor: road arcs, perpendicular facade casting, trench-map output.
//
// The pipeline behind utrench-extract, as a library (UrbanTrench::extract):
//   read_layers()  ->  split_roads()  ->  cast_arcs()  ->  write_trench_map()
// or run_extraction() for all of it. Units: metres; left/right relative to the arc's
// digitised direction (first vertex to last). Fatal problems throw ut::extract::Error.
//
// Example:
//   ut::extract::ExtractOptions opt;
//   opt.layers.osm_path = "helsinki-center-2019.osm.pbf";
//   opt.output_path = "hel.gpkg";
//   ut::extract::Summary s = ut::extract::run_extraction(opt);
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "urbantrench/extract/layers.hpp"

namespace ut {
namespace extract {

// A road piece between two nodes (intersections, line ends, profile changes).
struct Arc {
    // Stable: 53 bits of SHA-256 over the source id and the vertices on a 1 cm grid of the
    // metric CRS, in [1, 2^53 - 1]. The same features in any order give the same ids; an arc
    // repeated with its id, or a hash collision, takes the next free id in the order of
    // the arcs' content. Ids change when the geometry (or the chosen metric CRS) does.
    std::int64_t arc_id = 0;
    std::int64_t source_id = 0;
    std::string name, road_class;
    std::vector<XY> points;  // metric CRS, >= 2 points
    double length_m = 0.0;
};

// Splits road lines at nodes shared with another line (or with itself): OSM shared
// nodes, and lines that cross at a common vertex. Lines crossing without a common
// vertex (bridges) are not split. Arcs come in the order of the roads (source id, then
// geometry), then along each road; their ids do not depend on that order (see Arc).
std::vector<Arc> split_roads(const std::vector<Road> &roads);

// True when the region owns the arc: its midpoint (half its length along the line, in the
// metric CRS) taken to lon/lat lies in the region (Region::owns). One region of a tiling
// owns each arc, whatever the tiles read around it.
bool region_owns_arc(const Region &region, const Arc &arc, const MetricFrame &frame);

struct CastOptions {
    double station_spacing_m = 5.0;  // distance between casting stations along an arc
    double max_distance_m = 50.0;    // cast length each side; also the width of an open side
    // A facade whose bottom is at least this high does not stop a street-level cast
    // (a bridge or an overhanging building:part).
    double min_height_clearance_m = 3.0;
    // Optional: split arcs where the profile changes clearly.
    bool split_on_profile = false;
    double profile_threshold_m = 4.0;    // width or height change that counts as clear
    double profile_min_length_m = 20.0;  // a changed stretch must last at least this long
    int threads = 0;                     // 0 = hardware concurrency
};

// One side of an arc.
struct SideProfile {
    double width_m = 0.0;   // median distance centreline -> facade of the hits; max_distance_m if open
    double height_m = 0.0;  // median facade height of the hits; 0 if open
    double coverage = 0.0;  // hits / cast stations, 0..1
    double width_spread_m = 0.0, height_spread_m = 0.0;  // scaled MAD (1.4826 * MAD) of the hits
    int hits = 0;
    HeightSource source = HeightSource::none;  // majority source of the hits; none if open
    // Median, over the hits on a 3D model's walls, of the highest roof point over or behind
    // the wall hit (>= its height where a roof rises behind it); NaN if no hit had one.
    double ridge_m = std::numeric_limits<double>::quiet_NaN();
};

// Where one side of an arc opens onto a cross street at one of its end nodes (ut_openings,
// layout 1.2): the stretch of that side's facade line that the cross street's corridor
// crosses, along-track from the arc's first vertex (extended straight past its ends).
struct Opening {
    int side = 0;  // +1 left, -1 right
    double start_m = 0.0, end_m = 0.0;
    bool at_last_node = false;  // the node is the arc's last vertex (else its first)
    std::int64_t cross_arc_id = 0;
};

struct ArcProfile {
    Arc arc;
    int stations = 0;         // stations along the arc (>= 1)
    int stations_inside = 0;  // stations inside a footprint (passage, bridge): not cast
    SideProfile left, right;
    // Per cast station, in order: its along-track position on this arc and the facade distance
    // it found each side (NaN: none within the cast, or a station inside a footprint).
    std::vector<double> station_s_m, station_w_left_m, station_w_right_m;
    // ... and the height of the wall it hit each side (NaN where no facade was hit).
    std::vector<double> station_h_left_m, station_h_right_m;
    std::vector<Opening> openings;  // find_openings(); sorted by side (left first), then start
};

struct OpeningOptions {
    // Off by default (utrench-extract --openings): on the Berlin drive the SDK's rule made the
    // probabilistic mode's h50 and h95 worse (extract/README.md).
    bool enabled = false;
    // A street meeting the arc at a smaller angle is its continuation, not a cross street.
    double min_angle_deg = 30.0;
    // The cross street's facade distance each side is taken up to this (a side without a
    // facade has the cast's 50 m: a driveway into an open yard is not a 100 m wide street).
    double max_cross_half_width_m = 20.0;
    // Within the arc, the opening stops at the first station (from the node inward) whose cast
    // found this side's facade no farther than the side's width plus this.
    double station_tolerance_m = 4.0;
    std::size_t max_per_arc = 16;  // the SDK's UT_MAX_OPENINGS_PER_ARC; the widest are kept
};

// Fills each profile's openings from the road graph: at each end node of an arc (a vertex
// shared, on a 1 cm grid, with the end of another arc), every other arc there at
// min_angle_deg or more to it is a cross street on the side its direction leaves to; the
// opening is where that side's facade line (at the arc's own facade distance) meets the cross
// arc's two facade lines (at its left and right facade distances). Sides without a facade
// (coverage 0) get none. The cross arc's facade distances are capped at
// max_cross_half_width_m, and inside the arc the opening is cut back to the stations that
// found no facade at the side's width (station_tolerance_m): the graph says where a street
// meets, the stations how far the facade is really absent. cross_streets: arcs not written (a tile's neighbours) that still count
// as cross streets; may be empty.
void find_openings(std::vector<ArcProfile> &profiles, const std::vector<ArcProfile> &cross_streets,
                   const OpeningOptions &options);

struct CastStats {
    long stations = 0, stations_inside = 0, casts = 0, hits = 0;
};

// Casts every arc against the buildings. Output order and content do not depend on the
// thread count. progress (may be empty) is called with (arcs done, arcs total) from
// worker threads, serialised. ready (may be empty) is given every profile, in output
// order, as soon as it and those before it are cast, on a thread of its own while the cast
// goes on (the map writer takes the arcs so); it may not be given with split_on_profile
// (the pieces' ids are known only at the end). An exception from it stops the cast and is
// rethrown.
std::vector<ArcProfile> cast_arcs(const std::vector<Arc> &arcs, const std::vector<Building> &buildings,
                                  const CastOptions &options, CastStats *stats = nullptr,
                                  const std::function<void(size_t, size_t)> &progress = {},
                                  const std::function<void(const ArcProfile &)> &ready = {});

struct InputFile {
    std::string path, role;  // role: "osm", "roads", "buildings"
};

// Writes the GeoPackage atomically (temp file in the same folder, then rename()).
// metadata: extra keys (param.<name>, ...); the writer adds layout_version_major/minor,
// metric_crs, created_utc and software_version. Throws Error; on error no file is left
// and an existing file at path is untouched.
// The SHA-256 of input files already hashed, by path: a tile of a country-scale run need not
// hash a 10 GB input again. An entry is used only while the file's size and modification
// time are the ones recorded.
struct FileHash {
    long long size_bytes = 0, mtime_ns = 0;
    std::string sha256;
};
using HashCache = std::map<std::string, FileHash>;
// Reads a cache written by write_hash_cache(); throws Error if unreadable.
HashCache read_hash_cache(const std::string &path);
// Hashes the inputs (a folder: each file) and writes the cache as JSON, atomically.
void write_hash_cache(const std::string &path, const std::vector<InputFile> &inputs);
// The inputs of a map made from these layer options, with their roles.
std::vector<InputFile> map_inputs(const LayerOptions &layers);

// cache (may be NULL): hashes of inputs known already.
void write_trench_map(const std::string &path, const std::vector<ArcProfile> &profiles,
                      const MetricFrame &frame, const std::map<std::string, std::string> &metadata,
                      const std::vector<InputFile> &inputs, const HashCache *cache = nullptr);

struct ExtractOptions {
    LayerOptions layers;
    CastOptions cast;
    OpeningOptions openings;
    std::string output_path;
    // Optional: the map's quality report as JSON (report.cpp), written atomically after the map.
    std::string report_path;
    // Optional: the building height raster and facade mask as a GeoTIFF (height_map.hpp).
    std::string height_map_path;
    double height_map_cell_m = 1.0;
    bool progress = false;  // draw a progress bar on stderr
    // Optional: a hash cache (write_hash_cache) for the inputs' rows of ut_inputs.
    std::string hash_cache_path;
    // Optional: the map also as a UTB blob (docs/map-blob.md, write_map_blob), after the map.
    std::string blob_path;
};

struct Summary {
    size_t arcs = 0, buildings = 0, roads = 0;
    double arc_length_km = 0.0;
    size_t arcs_both_sides_covered = 0;                   // coverage >= 0.5 on both sides
    std::map<std::string, long> building_height_sources;  // per building
    std::map<std::string, long> side_height_sources;      // per arc side
    std::map<std::string, long> warnings;                 // skipped/odd features by reason
    CastStats cast;
    long pieces_merged = 0;
    double default_height_m = 0.0;
    int metric_epsg = 0;
    size_t arcs_not_owned = 0;  // with a region: arcs read around it that a neighbour owns
    size_t openings = 0;        // rows of ut_openings
    // Wall time of each stage; with threads the arcs are written while the cast goes on, so
    // seconds_cast includes that and seconds_write is what is left (commit, R-tree, rename).
    double seconds_read = 0.0, seconds_cast = 0.0, seconds_write = 0.0;
};

Summary run_extraction(const ExtractOptions &options);

struct MergeSummary {
    size_t tiles = 0, empty_tiles = 0, arcs = 0;
};

// Merges tile maps (made with a Region: --tile or --bbox) into one trench map, written
// atomically: the arcs of every tile, one R-tree, the tiles' common metadata plus
// merge.tiles, merge.arcs and merge.tile.NNNNNN ("REGION arcs=N PATH") per tile, counts
// summed, and in ut_inputs the tiles' inputs once each plus every tile (role 'tile').
// Throws Error, before writing anything, when an input is not a tile map, when two tiles'
// regions overlap, when an arc id is in two tiles, or when the tiles disagree on a
// parameter, the metric CRS or the layout (the message names both tiles and the key).
MergeSummary merge_trench_maps(const std::vector<std::string> &inputs, const std::string &output_path);

// What write_map_blob wrote.
struct BlobSummary {
    size_t bytes = 0, arcs = 0;
    size_t map_memory_bytes = 0;  // ut_map_from_blob_memory_size() on this machine
};

// Writes the UTB blob (docs/map-blob.md) of the trench map at map_path to blob_path, atomically
// (a temp file in its folder, then renamed; a device, FIFO or folder refused): the map read by
// the SDK's GeoPackage reader with every check of ut_map_open, its arcs, openings and layout
// version, and the map file's SHA-256. Throws Error (the blob path left as it was).
BlobSummary write_map_blob(const std::string &map_path, const std::string &blob_path);

// SHA-256 of a file as 64 lowercase hex digits; throws Error if unreadable.
std::string sha256_file(const std::string &path);
std::string sha256_hex(const std::string &bytes);

}  // namespace extract
}  // namespace ut
