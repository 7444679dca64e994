// UrbanTrench extractor: reading buildings and roads exactly as utrench-extract does.
//
// This is the stable C++ API of the extract library (target UrbanTrench::extract,
// namespace ut::extract). Other programs (the simulator, tests) call read_layers() to
// get the same footprints, heights and road lines that the extractor casts against,
// in the same local metric CRS, so that their results can be compared arc by arc.
//
// Units: metres (_m) in the metric CRS, degrees (_deg) for WGS84 lon/lat.
// Errors: read_layers() throws ut::extract::Error (a std::runtime_error) with a
// message naming the problem (missing file, layer, field, unreadable CRS, no road
// lines, a damaged file with GDAL's read error, a layer whose vertices mostly lie off
// the Earth in its CRS, roads spread over more than 500 km...). Skipped features
// (invalid/empty geometry, unparsable height, min_height at or above height, a
// building off the Earth or far from the roads) and dropped road vertices (off the
// Earth, far from the bulk of the roads) are not errors: they are counted in
// LayerData::warnings.
//
// Example:
//   ut::extract::LayerOptions opt;
//   opt.osm_path = "helsinki-center-2019.osm.pbf";
//   ut::extract::LayerData data = ut::extract::read_layers(opt);
//   for (const auto &b : data.buildings) use(b.outer, b.height_m);
//   double lon_deg, lat_deg;
//   data.frame.to_lonlat(data.roads[0].points[0], lon_deg, lat_deg);
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace ut {
namespace extract {

// A fatal input problem; what() is a message for the user.
class Error : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

// A point in the local metric CRS (x east, y north, metres).
struct XY {
    double x_m = 0.0;
    double y_m = 0.0;
};

// A closed ring; the first point is NOT repeated at the end. Outer rings are
// counter-clockwise, holes clockwise (Boost.Geometry's "ccw, open" convention).
using Ring = std::vector<XY>;

// Where a building's height came from. Strings (as stored in the map):
// "measured" (a numeric height tag/field), "levels" (levels x storey height),
// "parts" (the tallest building:part over the footprint), "default" (no usable
// height: the area's median known height or the fallback constant), "none"
// (only used for open arc sides in the map, never for a building).
// Where a height came from, best-founded first (ties between sources go to the earlier).
enum class HeightSource { citygml, cityjson, raster, measured, levels, parts, default_height, none };
inline constexpr std::size_t kNumHeightSources = 8;
const char *height_source_name(HeightSource source);

// A wall of a building from a 3D city model: a stretch of its footprint's outline with the
// heights of the surfaces standing on it (model3d.hpp), metres above the building's ground.
struct Wall {
    XY a, b;                // metric CRS, the footprint edge of the model
    double height_m = 0.0;  // the wall's top, median along it: where the roof starts above it
    double ridge_m = 0.0;   // the highest roof point over it or behind it (>= height_m)
};

// One building footprint (one polygon; a multipolygon source feature gives several
// Building entries with the same source_id). Tile pieces of one building (MVT input)
// are already merged into one footprint here.
struct Building {
    std::int64_t source_id = 0;  // OSM id / source FID (the first piece's for merged pieces)
    Ring outer;                  // metric CRS, ccw, open
    std::vector<Ring> holes;     // metric CRS, cw, open
    double height_m = 0.0;       // top of the facade above ground, > 0
    double min_height_m = 0.0;   // bottom of the facade above ground (0 unless the source says so)
    HeightSource height_source = HeightSource::default_height;
    int pieces = 1;  // source pieces merged into this footprint (MVT tile pieces)
    // 3D city models only: the building's ridge above its ground (NaN for any other source)
    // and its walls; a facade with no wall of its own within kWallMatchM has height_m and
    // ridge_m (wall_heights_at()).
    double ridge_m = std::numeric_limits<double>::quiet_NaN();
    std::vector<Wall> walls;
};

// A hit on a footprint's outline belongs to the building's wall nearest to it, if one is this
// close (the model's edge and the outline after union and repair are the same line to
// centimetres; a hit farther from every wall is on an edge the model gave no surfaces).
inline constexpr double kWallMatchM = 0.3;
// The facade heights of building b where a cast hits its outline at (x_m, y_m): the nearest
// wall's within kWallMatchM, else the building's (ridge NaN without a 3D model).
void wall_heights_at(const Building &b, double x_m, double y_m, double &height_m, double &ridge_m);

// One road line (not yet split at intersections).
struct Road {
    std::int64_t source_id = 0;  // OSM way id / source FID
    std::string name;            // empty if none
    std::string road_class;      // e.g. OSM highway value or MVT class
    std::vector<XY> points;      // metric CRS, >= 2 points, no repeated consecutive points
};

// The local metric CRS (the UTM zone of the median lon/lat of the road vertices) and
// conversions.
// Thread-safe: conversions may be called from several threads at once.
class MetricFrame {
  public:
    MetricFrame();  // an unset frame: epsg() == 0, conversions throw Error
    // The UTM zone (WGS84, EPSG 326zz / 327zz) containing lon/lat.
    static MetricFrame utm_for(double lon_deg, double lat_deg);
    // A frame from any EPSG code of a projected metric CRS; throws Error if PROJ does not know it.
    static MetricFrame from_epsg(int epsg);

    int epsg() const;         // e.g. 32635; 0 if unset
    std::string wkt() const;  // WKT2 of the CRS, empty if unset
    XY from_lonlat(double lon_deg, double lat_deg) const;
    void to_lonlat(const XY &p, double &lon_deg, double &lat_deg) const;
    // Many points at once (one call into PROJ): the same values as one by one.
    void to_lonlat(const std::vector<XY> &points, std::vector<double> &lon_deg, std::vector<double> &lat_deg) const;

  private:
    struct Impl;
    std::shared_ptr<Impl> impl_;
};

// A part of a larger extraction (a tile of a country-scale map, tiled_extraction in
// extract/README.md). The region owns the arcs whose midpoint lies in it; exactly one of
// a set of regions that cut the plane owns each arc:
//   - an XYZ web-mercator tile (zoom >= 0): the tile index of the midpoint's lon/lat is
//     (x, y), so neighbouring tiles never both own an arc;
//   - otherwise the half-open lon/lat box [min_lon_deg, max_lon_deg) x [min_lat_deg, max_lat_deg).
// read_layers() reads, through OGR spatial filters, the roads within the region plus
// halo_m, then every road that can share a node with them (the envelope of those roads),
// so that the owned arcs are split exactly as in a run over all the data; and the
// buildings within halo_m of the owned arcs (halo_m >= the cast length), then the
// outlines and parts within the envelope of those, so that heights from building:parts
// are the same too.
struct Region {
    double min_lon_deg = 0.0, min_lat_deg = 0.0, max_lon_deg = 0.0, max_lat_deg = 0.0;
    int zoom = -1;  // >= 0: an XYZ tile, bounds set from it by tile_region()
    long x = 0, y = 0;
    double halo_m = 50.0;
    bool owns(double lon_deg, double lat_deg) const;
    // "14/9345/4742" or "bbox:24.93,60.16,24.95,60.17": the key kept in the map's metadata.
    std::string name() const;
};

// Largest zoom accepted for --tile (a z22 tile is about 10 m wide).
inline constexpr int kMaxTileZoom = 22;
// The web-mercator tile index of lon/lat at a zoom (clamped to the grid).
void tile_of(double lon_deg, double lat_deg, int zoom, long &x, long &y);
// An XYZ tile as a Region; false (and a message in *why) for a zoom or index off the grid.
bool tile_region(int zoom, long x, long y, Region &out, std::string *why = nullptr);
// Parses "Z/X/Y" into a tile region; "minlon,minlat,maxlon,maxlat" (degrees) into a box.
bool parse_tile(const std::string &text, Region &out, std::string *why = nullptr);
bool parse_bbox(const std::string &text, Region &out, std::string *why = nullptr);

struct LayerOptions {
    // Either an OSM PBF/XML file (roads from drivable highway values, buildings from
    // building and building:part areas) ...
    std::string osm_path;
    // ... or any GDAL vector source for each (GPKG, Shapefile, GeoJSON, FlatGeobuf,
    // a folder of MVT tiles). Empty layer name: the only layer, or for MVT/OSM the
    // conventional one ("building"/"transportation", "multipolygons"/"lines").
    std::string buildings_path, buildings_layer;
    std::string roads_path, roads_layer;
    // ... or buildings from a 3D city model instead of buildings_path: a CityGML file
    // (LoD1/LoD2, 1.0/2.0) or a CityJSON file (1.0/1.1/2.0), a footprint and an eave height
    // per Building and BuildingPart, height source "citygml" / "cityjson". model_srs (e.g.
    // "EPSG:25833") is used when the file names no CRS.
    std::string citygml_path, cityjson_path, model_srs;
    // A CityGML file is streamed in batches of this many top-level members (0: the whole file
    // at once); the buildings do not depend on it, memory does.
    std::size_t citygml_batch_objects = 64;
    // Facade heights from a height raster for footprints of any source but a 3D model: an
    // nDSM (heights above ground), or a DSM with its DTM. Where a footprint has enough valid
    // samples (height_raster.hpp) the raster's height replaces the attribute's; source "raster".
    std::string height_raster_path, dsm_path, dtm_path;

    // Field names; empty = automatic (height: "height", "render_height"; min height:
    // "min_height", "render_min_height"; levels: "building:levels", "levels";
    // road class: "highway", "class", "fclass"). A named field that is absent is an Error.
    std::string height_field, min_height_field, levels_field, road_class_field, name_field;
    // Road classes kept; empty = the default drivable list (default_road_classes()).
    std::vector<std::string> road_classes;
    // Features whose "brunnel"/"tunnel" says tunnel are dropped (no facades underground).
    bool skip_tunnels = true;

    double storey_height_m = 3.0;
    // Heights equal (within kFillerToleranceM) to one of these are a source's filler for
    // "unknown", not a measurement: they are read as no height (then levels, then the
    // default). Not set: {3.66} when the height comes from a field named render_height
    // (OpenMapTiles writes 3.66 m, one storey, for a building with neither height nor
    // levels), none otherwise. Set to an empty list: none.
    std::optional<std::vector<double>> unknown_height_values;
    // Height for buildings without any usable height; NaN = the median known height
    // of the area's buildings, or fallback_height_m if none is known.
    double default_height_m = std::numeric_limits<double>::quiet_NaN();
    double fallback_height_m = 10.0;
    // Tile pieces closer than this are merged into one footprint (MVT input only,
    // or always if merge_pieces is forced on). Covers the ~0.4 m tile quantisation.
    double merge_tolerance_m = 0.5;
    enum class Merge { automatic, always, never } merge_pieces = Merge::automatic;
    // The metric CRS by EPSG code (a projected CRS in metres); 0 = the UTM zone of the bulk of
    // the road vertices (with a region: of the region's centre). Arc ids are computed in
    // it, so the tiles of one map must share it.
    int metric_epsg = 0;
    // Read only what the region needs (see Region); unset: everything.
    std::optional<Region> region;
    // Threads for reading and preparing the layers (0 = hardware concurrency): roads and
    // buildings read side by side, a GeoPackage buildings layer read in ranges of its
    // feature ids, footprints projected and repaired in chunks. The result does not
    // depend on it. run_extraction() sets it from CastOptions::threads.
    int threads = 1;
    // A GeoPackage buildings layer is split into ranges of feature ids of at least this many
    // features on average (each range costs a connection and its own pass over the index).
    long min_buildings_per_reader = 4096;
};

std::vector<std::string> default_road_classes();

// Tolerance of the filler match: the vector tiles store heights as float32.
inline constexpr double kFillerToleranceM = 0.005;
// The fillers used for a height field of this name when none are given (see above).
std::vector<double> default_unknown_height_values(const std::string &height_field_name);
// Parses "3.66,4" (metres, each > 0) or "none"; false for anything else.
bool parse_unknown_height_values(const std::string &text, std::vector<double> &values);

struct LayerData {
    MetricFrame frame;
    std::vector<Building> buildings;
    std::vector<Road> roads;  // sorted by source_id, then geometry: the input order does not matter
    // Skipped/odd features by reason, e.g. "building: invalid geometry (repaired)",
    // "building: unparsable height '3 floors'", "road: empty geometry".
    std::map<std::string, long> warnings;
    // Counters for the summary.
    long building_features_read = 0;            // source features (or pieces) with a polygon
    long road_features_read = 0;                // source features kept as roads
    long pieces_merged = 0;                     // pieces that were merged into another footprint
    double default_height_m = 0.0;              // the default actually used
    std::vector<double> unknown_height_values;  // the fillers actually used
    long filler_heights = 0;                    // heights read as unknown because they equal a filler
    long raster_heights = 0;                    // footprints whose height came from the height raster
    std::string buildings_driver, roads_driver;
};

// Reads and converts both layers. Throws Error on fatal problems.
LayerData read_layers(const LayerOptions &options);

// Parses a height value as found in OSM/GIS data: "12", "12.5 m", "12,5", "40'",
// "40 ft", "12'6\"". Returns false for anything else (NaN, <= 0, > 1000 m, words).
bool parse_height_m(const std::string &text, double &height_m);
// Parses a storey count ("5", "5.5"); false for garbage or values outside (0, 500].
bool parse_levels(const std::string &text, double &levels);

// Splits a command-line "PATH[:LAYER]": the whole argument is the path when it exists
// (paths may hold ':'), else the text after the last ':' is the layer. The CLIs that read
// layers (utrench-extract, utrench-sim) share it so they take the same options.
void split_path_layer(const std::string &arg, std::string &path, std::string &layer);

}  // namespace extract
}  // namespace ut
