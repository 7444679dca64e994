// utrench-predict outputs: the GeoPackage of per-station summaries (one layer per
// statistic, one of availability shares), the per-epoch CSV of one station, and PNG/SVG
// maps of the arcs coloured by a statistic. Every file is written under a temporary name
// in its folder and renamed, so a reader never sees half a file.
#pragma once

#include <string>
#include <vector>

#include "run.hpp"
#include "sky.hpp"
#include "stations.hpp"

namespace ut::predict {

// Throws std::runtime_error naming the file.
void write_geopackage(const std::string &path, const std::vector<Station> &stations, const RunResult &run,
                      const PredictConfig &cfg);

void write_series_csv(const std::string &path, const Station &station, double offset_m,
                      const std::vector<SkyEpoch> &sky, const std::vector<EpochPrediction> &series);

// What a map shows: stat (see stat_name) and which summary of it ("median", "p05", "p95"),
// or one of the shares "share_pdop_ok", "share_utpl_h_ok", "share_hpl_ok".
struct MapSpec {
    std::string key;  // e.g. "los.median", "share_utpl_h_ok"
    std::string title;
    std::string credit = "Map data \xC2\xA9 OpenStreetMap contributors, ODbL";
};
// Value of a unit under a map key; false for an unknown key.
bool map_value(const Unit &unit, const std::string &key, double *value);
// Writes stem.png and stem.svg (offset 0 units only are drawn).
void write_map(const std::string &stem, const std::vector<Station> &stations, const RunResult &run,
               const MapSpec &spec);

}  // namespace ut::predict
