// Merging tile maps (utrench-extract --tile/--bbox) into one trench map.
#include <algorithm>
#include <cstdlib>
#include <map>
#include <set>
#include <sstream>
#include <sys/stat.h>

#include <gdal_priv.h>
#include <ogrsf_frmts.h>

#include "urbantrench/extract/extract.hpp"
#include "gpkg_writer.hpp"
#include "urbantrench_tools/safe_output.hpp"

namespace ut {
namespace extract {

namespace {

struct DatasetCloser {
    void operator()(GDALDataset *ds) const { GDALClose(ds); }
};
using DatasetPtr = std::unique_ptr<GDALDataset, DatasetCloser>;

// Keys that differ from tile to tile by nature; every other key must agree.
bool per_tile_key(const std::string &k) {
    static const std::set<std::string> keys = {
        "created_utc",         "param.region",         "param.region_bounds_deg",    "param.region_arcs",
        "param.pieces_merged", "param.filler_heights", "param.height_raster_heights", "param.openings"};
    return keys.count(k) > 0;
}

// Counts summed over the tiles into the merged map's metadata.
const char *const kSummedKeys[] = {"param.pieces_merged", "param.filler_heights",
                                   "param.height_raster_heights", "param.openings"};

struct Tile {
    std::string path;
    std::map<std::string, std::string> meta;
    std::vector<InputRow> inputs;
    double bounds[4] = {0, 0, 0, 0};  // min lon, min lat, max lon, max lat
    long long arcs = 0;
    std::vector<OpeningRow> openings;  // ut_openings (layout 1.2; none in an older tile)
};

DatasetPtr open_map(const std::string &path) {
    struct stat st;
    if (::stat(path.c_str(), &st) != 0) throw Error("tile map '" + path + "': no such file");
    if (!S_ISREG(st.st_mode)) throw Error("tile map '" + path + "' is not a regular file");
    const char *drivers[] = {"GPKG", nullptr};
    CPLPushErrorHandler(CPLQuietErrorHandler);
    GDALDataset *ds = static_cast<GDALDataset *>(
        GDALOpenEx(path.c_str(), GDAL_OF_VECTOR | GDAL_OF_READONLY, drivers, nullptr, nullptr));
    CPLPopErrorHandler();
    if (!ds) throw Error("tile map '" + path + "': GDAL cannot open it as a GeoPackage");
    return DatasetPtr(ds);
}

// Rows of an SQL query as strings (the tables are small, or read column by column).
template <typename F>
void query(GDALDataset *ds, const std::string &sql, const std::string &path, F &&row) {
    CPLErrorReset();
    CPLPushErrorHandler(CPLQuietErrorHandler);
    OGRLayer *res = ds->ExecuteSQL(sql.c_str(), nullptr, nullptr);
    CPLPopErrorHandler();
    if (!res) {
        const std::string err = CPLGetLastErrorMsg();
        throw Error("tile map '" + path + "' is not a trench map (" + (err.empty() ? sql : err) + ")");
    }
    for (auto &f : *res) row(*f);
    ds->ReleaseResultSet(res);
}

Tile read_tile(const std::string &path) {
    Tile t;
    t.path = path;
    DatasetPtr ds = open_map(path);
    if (!ds->GetLayerByName("ut_arcs")) throw Error("tile map '" + path + "' has no ut_arcs layer");
    query(ds.get(), "SELECT key, value FROM ut_metadata", path,
          [&](OGRFeature &f) { t.meta[f.GetFieldAsString(0)] = f.GetFieldAsString(1); });
    query(ds.get(), "SELECT path, role, size_bytes, sha256 FROM ut_inputs", path, [&](OGRFeature &f) {
        t.inputs.push_back(InputRow{f.GetFieldAsString(0), f.GetFieldAsString(1), f.GetFieldAsInteger64(2),
                                    f.GetFieldAsString(3)});
    });
    if (t.meta["layout_version_major"] != "1")
        throw Error("tile map '" + path + "' has map layout " + t.meta["layout_version_major"] + "." +
                    t.meta["layout_version_minor"] + "; this merge writes layout 1.x");
    if (t.meta.count("param.region") == 0 || t.meta.count("param.region_bounds_deg") == 0)
        throw Error("'" + path +
                    "' is not a tile map (no param.region): it was made without --tile or --bbox, "
                    "so it owns no part of the plane and cannot be merged without overlap");
    std::istringstream b(t.meta["param.region_bounds_deg"]);
    char comma = 0;
    if (!(b >> t.bounds[0] >> comma >> t.bounds[1] >> comma >> t.bounds[2] >> comma >> t.bounds[3]))
        throw Error("tile map '" + path + "': unreadable param.region_bounds_deg '" +
                    t.meta["param.region_bounds_deg"] + "'");
    query(ds.get(), "SELECT COUNT(*) FROM ut_arcs", path,
          [&](OGRFeature &f) { t.arcs = f.GetFieldAsInteger64(0); });
    if (ds->GetLayerByName("ut_openings"))
        query(ds.get(), "SELECT arc_id, side, start_m, end_m, node, cross_arc_id FROM ut_openings ORDER BY fid", path,
              [&](OGRFeature &f) {
                  t.openings.push_back(OpeningRow{f.GetFieldAsInteger64(0), f.GetFieldAsInteger64(5),
                                                  std::string(f.GetFieldAsString(1)) == "left" ? +1 : -1,
                                                  f.GetFieldAsDouble(2), f.GetFieldAsDouble(3),
                                                  std::string(f.GetFieldAsString(4)) == "last"});
              });
    return t;
}

void check_same_parameters(const Tile &first, const Tile &t) {
    std::set<std::string> keys;
    for (const auto &kv : first.meta) keys.insert(kv.first);
    for (const auto &kv : t.meta) keys.insert(kv.first);
    for (const std::string &k : keys) {
        if (per_tile_key(k)) continue;
        auto a = first.meta.find(k), b = t.meta.find(k);
        const std::string va = a == first.meta.end() ? "(absent)" : a->second;
        const std::string vb = b == t.meta.end() ? "(absent)" : b->second;
        if (va == vb) continue;
        std::string hint;
        if (k == "param.default_height_m")
            hint =
                "; give every tile the same --default-height-m (scripts/extract-tiles takes it from a "
                "survey)";
        if (k == "metric_crs" || k == "metric_crs_wkt") hint = "; give every tile the same --metric-epsg";
        if (k.rfind("layout_version", 0) == 0) hint = "; extract every tile with the same utrench-extract";
        auto shorten = [](const std::string &v) { return v.size() > 60 ? v.substr(0, 57) + "..." : v; };
        throw Error("tile maps '" + first.path + "' and '" + t.path + "' do not match: " + k + " is '" +
                    shorten(va) + "' in one and '" + shorten(vb) + "' in the other" + hint);
    }
}

// Regions whose interiors meet would both own arcs: the tiling must cut the plane.
void check_no_overlap(const std::vector<Tile> &tiles) {
    std::vector<size_t> order(tiles.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(),
              [&](size_t a, size_t b) { return tiles[a].bounds[0] < tiles[b].bounds[0]; });
    for (size_t i = 0; i < order.size(); ++i) {
        const Tile &a = tiles[order[i]];
        for (size_t j = i + 1; j < order.size() && tiles[order[j]].bounds[0] < a.bounds[2]; ++j) {
            const Tile &b = tiles[order[j]];
            if (b.bounds[1] < a.bounds[3] && a.bounds[1] < b.bounds[3])
                throw Error("tile maps '" + a.path + "' (" + a.meta.at("param.region") + ") and '" + b.path +
                            "' (" + b.meta.at("param.region") + ") overlap: an arc would be owned twice");
        }
    }
}

}  // namespace

MergeSummary merge_trench_maps(const std::vector<std::string> &inputs, const std::string &output_path) {
    GDALAllRegister();
    if (output_path.empty()) throw Error("no output path given (-o FILE.gpkg)");
    const std::string refused = ut::io::check_output_path(output_path, nullptr);
    if (!refused.empty()) throw Error(refused);
    if (inputs.empty()) throw Error("no tile maps to merge");
    std::vector<Tile> tiles;
    tiles.reserve(inputs.size());
    for (const std::string &in : inputs) {
        if (in == output_path) throw Error("the output '" + output_path + "' is also an input");
        tiles.push_back(read_tile(in));
        check_same_parameters(tiles.front(), tiles.back());
    }
    check_no_overlap(tiles);

    // Ids: every arc's id must be unique over the tiles (the extractor derives ids from the
    // source and the geometry, so a repeat means two tiles own one arc, or a hash collision).
    std::vector<std::pair<long long, std::uint32_t>> ids;
    for (std::uint32_t t = 0; t < tiles.size(); ++t) {
        DatasetPtr ds = open_map(tiles[t].path);
        query(ds.get(), "SELECT arc_id FROM ut_arcs", tiles[t].path,
              [&](OGRFeature &f) { ids.emplace_back(f.GetFieldAsInteger64(0), t); });
    }
    std::sort(ids.begin(), ids.end());
    for (size_t i = 1; i < ids.size(); ++i)
        if (ids[i].first == ids[i - 1].first)
            throw Error("arc id " + std::to_string(ids[i].first) + " is in both '" +
                        tiles[ids[i - 1].second].path + "' and '" + tiles[ids[i].second].path +
                        "': the tiles overlap, or two arcs' ids collide");

    MergeSummary sum;
    sum.tiles = tiles.size();
    sum.arcs = ids.size();
    std::map<std::string, std::string> meta;
    for (const auto &kv : tiles.front().meta)
        if (!per_tile_key(kv.first) && kv.first.rfind("layout_version", 0) != 0 &&
            kv.first != "software_version")
            meta[kv.first] = kv.second;
    for (const char *k : kSummedKeys) {
        long long total = 0;
        bool any = false;
        for (const Tile &t : tiles) {
            auto it = t.meta.find(k);
            if (it == t.meta.end()) continue;
            total += std::atoll(it->second.c_str());
            any = true;
        }
        if (any) meta[k] = std::to_string(total);
    }
    meta["merge.tiles"] = std::to_string(tiles.size());
    meta["merge.arcs"] = std::to_string(ids.size());
    std::vector<InputRow> rows;
    std::set<std::string> seen;
    for (size_t i = 0; i < tiles.size(); ++i) {
        const Tile &t = tiles[i];
        char key[32];
        std::snprintf(key, sizeof key, "merge.tile.%06zu", i + 1);
        meta[key] = t.meta.at("param.region") + " arcs=" + std::to_string(t.arcs) + " " + t.path;
        if (t.arcs == 0) ++sum.empty_tiles;
        for (const InputRow &r : t.inputs)
            if (seen.insert(r.role + "\n" + r.path + "\n" + r.sha256).second) rows.push_back(r);
    }
    // The tiles themselves, with the role 'tile' (ut_inputs.role is free text).
    for (const Tile &t : tiles) {
        struct stat st;
        ::stat(t.path.c_str(), &st);
        rows.push_back(InputRow{t.path, "tile", static_cast<long long>(st.st_size), sha256_file(t.path)});
    }
    std::vector<OpeningRow> openings;
    for (const Tile &t : tiles) openings.insert(openings.end(), t.openings.begin(), t.openings.end());
    write_map_file(
        output_path,
        [&](OGRLayer &out) {
            for (const Tile &t : tiles) {
                DatasetPtr ds = open_map(t.path);
                OGRLayer *in = ds->GetLayerByName("ut_arcs");
                if (!in) throw Error("tile map '" + t.path + "' lost its ut_arcs layer");
                in->ResetReading();
                for (auto &f : *in) {
                    OGRFeature copy(out.GetLayerDefn());
                    if (copy.SetFrom(f.get(), TRUE) != OGRERR_NONE)
                        throw Error("cannot copy an arc of '" + t.path + "'");
                    copy.SetFID(OGRNullFID);
                    if (out.CreateFeature(&copy) != OGRERR_NONE)
                        throw Error("cannot write an arc of '" + t.path + "' to the merged map");
                }
            }
        },
        meta, rows, openings);
    return sum;
}

}  // namespace extract
}  // namespace ut
