#include "replay.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <deque>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>

#include "core/angles.hpp"
#include "core/geodesy.hpp"
#include "outputs.hpp"
#include "stats.hpp"
#include "street_tracker.hpp"
#include "urbantrench/ut.h"
#include "urbantrench_tools/cli.hpp"
#include "urbantrench_tools/safe_output.hpp"
#include "ut/gnss/corrections.hpp"
#include "ut/gnss/ephemeris.hpp"
#include "ut/gnss/rinex_nav.hpp"
#include "ut/gnss/truth.hpp"

namespace ut::replay {

namespace {

using ut::gnss::GpsTime;
using ut::gnss::SatId;
using ut::gnss::System;

const char *const kModeNames[UT_NUM_MODES] = {"standard", "los-only", "corrected", "probabilistic"};

// A CSV-safe token per status ("ok", "too_few_satellites", ...): the enum name without
// its UT_ERR_ prefix, lower case. The long sentence of ut_status_str() is for people.
const char *status_token(ut_status s) {
    switch (s) {
#define UT_TOKEN(name, token) \
    case name:                \
        return token;
        UT_TOKEN(UT_OK, "ok")
        UT_TOKEN(UT_ERR_NULL_ARGUMENT, "null_argument")
        UT_TOKEN(UT_ERR_NOT_FINITE, "not_finite")
        UT_TOKEN(UT_ERR_WIDTH_NOT_POSITIVE, "width_not_positive")
        UT_TOKEN(UT_ERR_HEIGHT_NEGATIVE, "height_negative")
        UT_TOKEN(UT_ERR_ELEVATION_OUT_OF_RANGE, "elevation_out_of_range")
        UT_TOKEN(UT_ERR_ANTENNA_OUTSIDE_TRENCH, "antenna_outside_trench")
        UT_TOKEN(UT_ERR_INVALID_CONFIG, "invalid_config")
        UT_TOKEN(UT_ERR_LATITUDE_OUT_OF_RANGE, "latitude_out_of_range")
        UT_TOKEN(UT_ERR_DISTANCE_NOT_POSITIVE, "distance_not_positive")
        UT_TOKEN(UT_ERR_UNKNOWN_CONSTELLATION, "unknown_constellation")
        UT_TOKEN(UT_ERR_INVALID_MODE, "invalid_mode")
        UT_TOKEN(UT_ERR_MAP_NOT_FOUND, "map_not_found")
        UT_TOKEN(UT_ERR_MAP_NOT_GEOPACKAGE, "map_not_geopackage")
        UT_TOKEN(UT_ERR_MAP_VERSION, "map_version")
        UT_TOKEN(UT_ERR_MAP_CORRUPT, "map_corrupt")
        UT_TOKEN(UT_ERR_MAP_EMPTY, "map_empty")
        UT_TOKEN(UT_ERR_MAP_NO_ARC_NEAR, "map_no_arc_near")
        UT_TOKEN(UT_ERR_TOO_FEW_SATELLITES, "too_few_satellites")
        UT_TOKEN(UT_ERR_TOO_MANY_SATELLITES, "too_many_satellites")
        UT_TOKEN(UT_ERR_DUPLICATE_SATELLITE, "duplicate_satellite")
        UT_TOKEN(UT_ERR_POSITION_NOT_NEAR_EARTH, "position_not_near_earth")
        UT_TOKEN(UT_ERR_SATELLITE_NOT_IN_ORBIT, "satellite_not_in_orbit")
        UT_TOKEN(UT_ERR_ALL_BELOW_HORIZON, "all_below_horizon")
        UT_TOKEN(UT_ERR_MAP_MISMATCH, "map_mismatch")
        UT_TOKEN(UT_ERR_SINGULAR_GEOMETRY, "singular_geometry")
        UT_TOKEN(UT_ERR_NOT_CONVERGED, "not_converged")
        UT_TOKEN(UT_ERR_NO_MAP, "no_map")
        UT_TOKEN(UT_ERR_SIGMA_NOT_POSITIVE, "sigma_not_positive")
        UT_TOKEN(UT_ERR_TIME_OUT_OF_RANGE, "time_out_of_range")
        UT_TOKEN(UT_ERR_INTEGRITY_FAILED, "integrity_failed")
        UT_TOKEN(UT_ERR_INTEGRITY_UNAVAILABLE, "integrity_unavailable")
        UT_TOKEN(UT_ERR_COVARIANCE_NOT_FINITE, "covariance_not_finite")
        UT_TOKEN(UT_ERR_SIGMA_OUT_OF_RANGE, "sigma_out_of_range")
        UT_TOKEN(UT_ERR_OUT_OF_MEMORY, "out_of_memory")
        UT_TOKEN(UT_ERR_INTERNAL, "internal")
#undef UT_TOKEN
        // A status newer than this table still gets a CSV-safe token.
        default:
            break;
    }
    return "unknown_status";
}

bool constellation_of(System s, ut_constellation *c) {
    switch (s) {
        case System::Gps:
            *c = UT_CONSTELLATION_GPS;
            return true;
        case System::Glonass:
            *c = UT_CONSTELLATION_GLONASS;
            return true;
        case System::Galileo:
            *c = UT_CONSTELLATION_GALILEO;
            return true;
        case System::Beidou:
            *c = UT_CONSTELLATION_BEIDOU;
            return true;
        case System::Qzss:
            *c = UT_CONSTELLATION_QZSS;
            return true;
        default:
            return false;
    }
}

const char *path_token(ut_path p) {
    switch (p) {
        case UT_PATH_LOS:
            return "los";
        case UT_PATH_ONE_REFLECTION:
            return "one";
        case UT_PATH_TWO_REFLECTIONS:
            return "two";
        case UT_PATH_BLOCKED:
            return "blocked";
    }
    return "none";
}

// RTKLIB's URA table (IS-GPS-200 20.3.3.3.1.3), to turn a broadcast accuracy in metres
// back into the variance RTKLIB assigns to it.
double ura_variance_m2(double accuracy_m) {
    static const double kUra[] = {2.4,  3.4,   4.85,  6.85,  9.65,   13.65,  24.0,  48.0,
                                  96.0, 192.0, 384.0, 768.0, 1536.0, 3072.0, 6144.0};
    for (double u : kUra)
        if (accuracy_m <= u) return u * u;
    return 6144.0 * 6144.0;
}

// Geodetic point under the mean direction of the satellites: a starting point a few
// thousand kilometres from the receiver at worst, from which Gauss-Newton converges.
Eigen::Vector3d centroid_start(const ut_epoch &e) {
    Eigen::Vector3d m = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < e.num_satellites; ++i) {
        const Eigen::Vector3d s(e.sats[i].sat_ecef_m[0], e.sats[i].sat_ecef_m[1], e.sats[i].sat_ecef_m[2]);
        m += s.normalized();
    }
    return m.norm() > 0 ? Eigen::Vector3d(m.normalized() * kWgs84A_m) : Eigen::Vector3d(kWgs84A_m, 0, 0);
}

void set_rough(ut_epoch *e, const Eigen::Vector3d &ecef) {
    const Geodetic g = ecef_to_geodetic(ecef);
    e->rough_lat_deg = g.lat_rad * kDegPerRad;
    e->rough_lon_deg = g.lon_rad * kDegPerRad;
    e->rough_height_m = std::clamp(g.height_m, -5000.0, 50000.0);
}

struct TrackPoint {
    GpsTime t;
    double lat_deg, lon_deg, height_m;
    int num_used;
    double hpl_m, utpl_h_m, err_h_m;
};

void progress_bar(std::size_t done, std::size_t total) {
    const int width = 40;
    const double f = total ? static_cast<double>(done) / static_cast<double>(total) : 1.0;
    const int filled = static_cast<int>(f * width);
    std::fprintf(stderr, "\r[%.*s%*s] %3d%% %zu/%zu epochs", filled,
                 "########################################", width - filled, "", static_cast<int>(f * 100.0),
                 done, total);
    if (done == total) std::fprintf(stderr, "\n");
    std::fflush(stderr);
}

}  // namespace

bool apply_solver_setting(const std::string &key, double value, ut_solver_config *cfg, std::ostream &err) {
    struct Field {
        const char *name;
        double *d;
        int *i;
    };
    const Field fields[] = {
        {"sigma0_m", &cfg->sigma0_m, nullptr},
        {"min_weight_elevation_deg", &cfg->min_weight_elevation_deg, nullptr},
        {"cn0_ref_dbhz", &cfg->cn0_ref_dbhz, nullptr},
        {"cn0_max_penalty_db", &cfg->cn0_max_penalty_db, nullptr},
        {"iono_sigma_m", &cfg->iono_sigma_m, nullptr},
        {"reclassify_iterations", nullptr, &cfg->reclassify_iterations},
        {"max_iterations", nullptr, &cfg->max_iterations},
        {"convergence_m", &cfg->convergence_m, nullptr},
        {"antenna_height_m", &cfg->antenna_height_m, nullptr},
        {"match_radius_m", &cfg->match_radius_m, nullptr},
        {"ramp_width_los_deg", &cfg->ramp_width_los_deg, nullptr},
        {"ramp_width_reflection_deg", &cfg->ramp_width_reflection_deg, nullptr},
        {"lateral_sigma_m", &cfg->lateral_sigma_m, nullptr},
        {"blocked_extra_path_mean_m", &cfg->blocked_extra_path_mean_m, nullptr},
        {"blocked_extra_path_sigma_m", &cfg->blocked_extra_path_sigma_m, nullptr},
        {"prob_deweight", nullptr, &cfg->prob_deweight},
        {"k_hpl", &cfg->k_hpl, nullptr},
        {"k_utpl", &cfg->k_utpl, nullptr},
        {"prior_floor", &cfg->prior_floor, nullptr},
        {"cn0_evidence", nullptr, &cfg->cn0_evidence},
        {"cn0_los_zenith_dbhz", &cfg->cn0_los_zenith_dbhz, nullptr},
        {"cn0_los_rolloff_db", &cfg->cn0_los_rolloff_db, nullptr},
        {"cn0_sigma_db", &cfg->cn0_sigma_db, nullptr},
        {"cn0_reflection_loss_db", &cfg->cn0_reflection_loss_db, nullptr},
        {"residual_evidence", nullptr, &cfg->residual_evidence},
        {"residual_sigma_scale", &cfg->residual_sigma_scale, nullptr},
        {"utpl_variance_factor", nullptr, &cfg->utpl_variance_factor},
        {"integrity_monitoring", nullptr, &cfg->integrity_monitoring},
        {"max_exclusions", nullptr, &cfg->max_exclusions},
        {"false_alarm_prob", &cfg->false_alarm_prob, nullptr},
        {"integrity_risk_h_prob", &cfg->integrity_risk_h_prob, nullptr},
        {"integrity_risk_v_prob", &cfg->integrity_risk_v_prob, nullptr},
        {"sat_fault_prob", &cfg->sat_fault_prob, nullptr},
        {"nlos_fault_prob", &cfg->nlos_fault_prob, nullptr},
        {"max_unmonitored_prob", &cfg->max_unmonitored_prob, nullptr},
        {"cn0_reference_learned", nullptr, &cfg->cn0_reference_learned},
        {"cn0_ref_prior_weight", &cfg->cn0_ref_prior_weight, nullptr},
        {"cn0_ref_quantile", &cfg->cn0_ref_quantile, nullptr},
        {"cn0_ref_time_constant_s", &cfg->cn0_ref_time_constant_s, nullptr},
        {"cn0_ref_los_threshold", &cfg->cn0_ref_los_threshold, nullptr},
        {"cn0_prior_max_log_ratio", &cfg->cn0_prior_max_log_ratio, nullptr},
        {"persistence_weight", &cfg->persistence_weight, nullptr},
        {"persistence_time_constant_s", &cfg->persistence_time_constant_s, nullptr},
        {"persistence_max_gap_s", &cfg->persistence_max_gap_s, nullptr},
        {"persistence_max_turn_deg", &cfg->persistence_max_turn_deg, nullptr},
        {"velocity_estimation", nullptr, &cfg->velocity_estimation},
        {"carrier_smoothing", nullptr, &cfg->carrier_smoothing},
        {"carrier_smoothing_window_s", &cfg->carrier_smoothing_window_s, nullptr},
        {"carrier_slip_threshold_m", &cfg->carrier_slip_threshold_m, nullptr},
        {"range_rate_sigma_mps", &cfg->range_rate_sigma_mps, nullptr},
        {"prediction_accel_sigma_mps2", &cfg->prediction_accel_sigma_mps2, nullptr},
        {"prediction_speed_sigma_mps", &cfg->prediction_speed_sigma_mps, nullptr},
        {"road_sigma_m", &cfg->road_sigma_m, nullptr},
        {"road_gate_chi2", &cfg->road_gate_chi2, nullptr},
    };
    if (key == "state_decision") {  // 0 evidence (default), 1 geometry alone (the paper's)
        cfg->state_decision = static_cast<ut_state_decision>(static_cast<int>(value));
        return true;
    }
    for (const Field &f : fields) {
        if (key != f.name) continue;
        if (f.d)
            *f.d = value;
        else
            *f.i = static_cast<int>(value);
        return true;
    }
    err << "utrench-replay: --set: no numeric solver field '" << key << "'\n";
    return false;
}

std::string usage() {
    return "usage: utrench-replay --obs FILE --nav FILE [--nav FILE...] [--map MAP.gpkg] [--truth FILE]\n"
           "                      [--truth-start WEEK,TOW] [--mode "
           "standard|los-only|corrected|probabilistic|all]\n"
           "                      [--elevation-mask-deg 10] [--weights sdk|rtklib] [--systems GRECJ]\n"
           "                      [--codes G:C1C,C1W;E:C1X] [--no-klobuchar] [--no-progress] [--quiet]\n"
           "                      [--street-tracking on|off] [--set FIELD=VALUE...] -o OUTDIR\n"
           "\n"
           "Replays a recorded drive through the UrbanTrench solver, epoch by epoch.\n"
           "  --obs FILE            RINEX 2.11 / 3.0x observation file\n"
           "  --nav FILE            RINEX 2 GPS (.n) / GLONASS (.g) or RINEX 3 navigation file; repeatable\n"
           "  --map MAP.gpkg        trench map (utrench-extract); without it only 'standard' runs\n"
           "  --truth FILE          reference trajectory: smartLoc point3 text, truth.csv (lat/lon/height)\n"
           "                        or gps_week,tow_s,x_m,y_m,z_m CSV\n"
           "  --truth-start W,TOW   GPS week and TOW of point3 t = 0 (default: the first observation epoch)\n"
           "  --mode M              one mode, a comma list, or 'all' (default all)\n"
           "  --elevation-mask-deg  satellites below it are not used (default 10)\n"
           "  --weights sdk|rtklib  the SDK's elevation + C/N0 model (default) or RTKLIB's pntpos defaults\n"
           "  --systems LETTERS     systems to use, RINEX letters (default GRECJ)\n"
           "  --codes SPEC          pseudorange code priority per system, e.g. 'G:C1C,C1W;C:C2I'\n"
           "  --no-klobuchar        ignore the broadcast ionosphere coefficients (no iono correction)\n"
           "  --street-tracking on|off  weigh the candidate arcs around the rough fix by how well each\n"
           "                        explains the measurements, with continuity along the drive (default on)\n"
           "  --cn0-offset-db DB    add DB to every C/N0 (replay as a receiver with other C/N0 levels)\n"
           "  --rough-fix predicted|standard  the next epoch's rough fix and heading: the solver's\n"
           "                        prediction from its last solution and Doppler velocity (default; where\n"
           "                        the epoch had no Doppler, as standard), or the last standard fix and\n"
           "                        the heading of successive standard fixes\n"
           "  --no-doppler          give the solver no Doppler or carrier (as a receiver without them)\n"
           "  --road-sigma-m M      the road constraint of a vehicle (ut.h): the trench modes' positions\n"
           "                        pulled toward the matched arc's axis with this sigma (default 4; 0 off)\n"
           "  --set FIELD=VALUE     set a numeric ut_solver_config field (e.g. sigma0_m=2); repeatable;\n"
           "                        state_decision=1 decides LOS-only/corrected states by the geometry "
           "alone\n"
           "  -o OUTDIR             output folder (created if missing): epochs.csv, satellites.csv,\n"
           "                        summary.json, summary.csv, track_<mode>.geojson, tracks.kml\n"
           "Exit status: 0 done, 1 unusable input, 2 outputs not writable, 64 bad command line.\n";
}

namespace {

// The command line into o; a bad one throws ut::cli::UsageError. false: -h, the usage printed.
bool read_command_line(int argc, char **argv, std::ostream &out, Options &o) {
    using ut::cli::UsageError;
    ut::cli::Args args(argc, argv);
    while (args.next()) {
        const std::string &a = args.option();
        if (args.is("-h") || args.is("--help")) {
            out << usage();
            return false;
        } else if (args.is("--obs")) {
            o.obs_path = args.value();
        } else if (args.is("--nav")) {
            o.nav_paths.push_back(args.value());
        } else if (args.is("--map")) {
            o.map_path = args.value();
        } else if (args.is("--truth")) {
            o.truth_path = args.value();
        } else if (args.is("-o") || args.is("--out")) {
            o.out_dir = args.value();
        } else if (args.is("--truth-start")) {
            GpsTime t{0, 0.0};
            args.week_tow(&t.week, &t.tow_s);
            o.truth_start = t;
        } else if (args.is("--mode")) {
            const std::string v = args.value();
            o.modes.clear();
            std::stringstream ss(v);
            std::string m;
            while (std::getline(ss, m, ',')) {
                if (m == "all") {
                    o.modes = {UT_MODE_STANDARD, UT_MODE_LOS_ONLY, UT_MODE_CORRECTED, UT_MODE_PROBABILISTIC};
                    continue;
                }
                int found = -1;
                for (int k = 0; k < UT_NUM_MODES; ++k)
                    if (m == kModeNames[k]) found = k;
                if (found < 0)
                    throw UsageError{"unknown mode '" + m +
                                     "' (standard, los-only, corrected, probabilistic, all)"};
                bool dup = false;
                for (int k : o.modes) dup = dup || k == found;
                if (!dup) o.modes.push_back(found);
            }
            if (o.modes.empty()) throw UsageError{"--mode is empty"};
        } else if (args.is("--set")) {
            const std::string v = args.value();
            const auto eq = v.find('=');
            double x = 0.0;
            ut_solver_config probe = ut_solver_config_default();
            std::ostringstream unknown_field;  // apply_solver_setting's own line, if it has one
            if (eq == std::string::npos || !ut::cli::parse_number(v.substr(eq + 1), &x) ||
                !apply_solver_setting(v.substr(0, eq), x, &probe, unknown_field))
                throw UsageError{"--set wants FIELD=NUMBER (a ut_solver_config field), got '" + v + "'" +
                                 (unknown_field.str().empty() ? "" : ": no such numeric field")};
            o.solver_settings.emplace_back(v.substr(0, eq), x);
        } else if (args.is("--cn0-offset-db")) {
            o.cn0_offset_db = args.number_in(-60.0, 60.0);
        } else if (args.is("--rough-fix")) {
            const std::string v = args.value();
            if (v != "predicted" && v != "standard")
                throw UsageError{"--rough-fix is predicted or standard, got '" + v + "'"};
            o.predicted_rough_fix = v == "predicted";
        } else if (args.is("--road-sigma-m")) {
            o.road_sigma_m = args.number_in(0.0, 1000.0);
        } else if (args.is("--no-doppler")) {
            o.use_doppler = false;
        } else if (args.is("--street-tracking")) {
            const std::string v = args.value();
            if (v != "on" && v != "off") throw UsageError{"--street-tracking is on or off, got '" + v + "'"};
            o.street_tracking = v == "on";
        } else if (args.is("--elevation-mask-deg")) {
            const double mask = args.number();
            if (mask < 0.0 || mask >= 90.0)
                throw UsageError{"--elevation-mask-deg wants a number in [0, 90)"};
            o.elevation_mask_deg = mask;
        } else if (args.is("--weights")) {
            const std::string v = args.value();
            if (v == "sdk")
                o.weights = WeightModel::Sdk;
            else if (v == "rtklib")
                o.weights = WeightModel::Rtklib;
            else
                throw UsageError{"--weights is sdk or rtklib, got '" + v + "'"};
        } else if (args.is("--systems")) {
            o.systems = args.value();
            for (char c : o.systems)
                if (std::string("GRECJ").find(c) == std::string::npos)
                    throw UsageError{std::string("--systems takes letters of G R E C J, got '") + c + "'"};
        } else if (args.is("--codes")) {
            std::stringstream ss(args.value());
            std::string part;
            while (std::getline(ss, part, ';')) {
                const auto colon = part.find(':');
                const auto sys =
                    part.size() > 2 && colon == 1 ? gnss::system_from_letter(part[0]) : std::nullopt;
                if (!sys)
                    throw UsageError{"--codes wants SYS:CODE,CODE;... e.g. G:C1C,C1W, got '" + part + "'"};
                std::vector<std::string> codes;
                std::stringstream cs(part.substr(2));
                std::string c;
                while (std::getline(cs, c, ','))
                    if (c.size() == 3) codes.push_back(c);
                o.priority.pseudorange_codes[*sys] = codes;
            }
        } else if (args.is("--no-klobuchar")) {
            o.use_klobuchar = false;
        } else if (args.is("--no-progress")) {
            o.progress = false;
        } else if (args.is("--quiet")) {
            o.quiet = true;
        } else {
            throw UsageError{"unknown argument '" + a + "'\n" + usage()};
        }
    }
    if (o.obs_path.empty() || o.nav_paths.empty() || o.out_dir.empty())
        throw UsageError{"--obs, --nav and -o are required\n" + usage()};
    return true;
}

}  // namespace

std::optional<Options> parse_command_line(int argc, char **argv, std::ostream &out, std::ostream &err,
                                          bool *exit_now) {
    Options o;
    o.modes = {UT_MODE_STANDARD, UT_MODE_LOS_ONLY, UT_MODE_CORRECTED, UT_MODE_PROBABILISTIC};
    *exit_now = false;
    try {
        if (!read_command_line(argc, argv, out, o)) {
            *exit_now = true;
            return std::nullopt;
        }
    } catch (const ut::cli::UsageError &e) {
        err << "utrench-replay: " << e.message << "\n";
        return std::nullopt;
    }
    return o;
}

namespace {

// The replay's inputs, read and checked.
struct Inputs {
    gnss::Diagnostics obs_diag;
    gnss::ObsFile obs;
    gnss::EphemerisStore store;
    std::size_t nav_warnings = 0;
    gnss::Truth truth;
    std::size_t truth_warnings = 0;
};

// Reads the observations, the navigation files and the truth. Returns 0, or the exit status
// after saying why on err.
int load_inputs(const Options &opt, std::ostream &err, Inputs *in) {
    gnss::ObsReadOptions read_opt;
    read_opt.priority = opt.priority;
    try {
        in->obs = gnss::read_rinex_obs(opt.obs_path, read_opt, &in->obs_diag);
    } catch (const std::exception &ex) {
        err << "utrench-replay: " << opt.obs_path << ": " << ex.what() << "\n";
        return 1;
    }
    if (in->obs_diag.warning_count && !opt.quiet)
        err << "utrench-replay: " << in->obs_diag.warning_count << " warnings in " << opt.obs_path << ":\n"
            << in->obs_diag.summary(10);
    if (in->obs.epochs.empty()) {
        err << "utrench-replay: " << opt.obs_path << " holds no usable observation epoch\n";
        return 1;
    }
    for (const std::string &p : opt.nav_paths) {
        gnss::Diagnostics d;
        try {
            in->store.add(gnss::read_rinex_nav(p, &d));
        } catch (const std::exception &ex) {
            err << "utrench-replay: " << p << ": " << ex.what() << "\n";
            return 1;
        }
        in->nav_warnings += d.warning_count;
        if (d.warning_count && !opt.quiet)
            err << "utrench-replay: " << d.warning_count << " warnings in " << p << ":\n" << d.summary(10);
    }
    if (in->store.size() == 0) {
        err << "utrench-replay: the navigation files hold no usable ephemeris\n";
        return 1;
    }
    if (!opt.truth_path.empty()) {
        gnss::Diagnostics d;
        gnss::TruthReadOptions topt;
        topt.point3_start = opt.truth_start ? *opt.truth_start : in->obs.epochs.front().time;
        try {
            in->truth = gnss::read_truth(opt.truth_path, topt, &d);
        } catch (const std::exception &ex) {
            err << "utrench-replay: " << opt.truth_path << ": " << ex.what() << "\n";
            return 1;
        }
        in->truth_warnings = d.warning_count;
        if (d.warning_count && !opt.quiet)
            err << "utrench-replay: " << d.warning_count << " warnings in " << opt.truth_path << ":\n"
                << d.summary(10);
        if (in->truth.samples.empty()) {
            err << "utrench-replay: " << opt.truth_path << " holds no usable truth position\n";
            return 1;
        }
    }
    return 0;
}

using MapPtr = std::unique_ptr<ut_map, void (*)(ut_map *)>;
using SolverPtr = std::unique_ptr<ut_solver, void (*)(ut_solver *)>;

// The map, the solver of the requested modes, and the standard-only solver that bootstraps a
// rough fix when there is none.
struct Solvers {
    MapPtr map{nullptr, ut_map_close};
    SolverPtr solver{nullptr, ut_solver_destroy};
    SolverPtr boot{nullptr, ut_solver_destroy};
    bool want[UT_NUM_MODES] = {true, false, false, false};  // standard is the rough fix of the next epoch
    bool requested[UT_NUM_MODES] = {false, false, false, false};
    gnss::KlobucharParams klob;
};

// Opens the map and makes the solvers. Returns 0, or the exit status after saying why.
int make_solvers(const Options &opt, const Inputs &in, std::ostream &err, Solvers *sv) {
    if (!opt.map_path.empty()) {
        ut_map *map = nullptr;
        const ut_status st = ut_map_open(opt.map_path.c_str(), &map);
        if (st != UT_OK) {
            err << "utrench-replay: cannot open map " << opt.map_path << ": " << ut_status_str(st) << "\n";
            return 1;
        }
        sv->map.reset(map);
    }
    bool *want = sv->want;
    for (int m : opt.modes) sv->requested[m] = want[m] = true;
    bool map_modes_refused = false;
    if (!sv->map) {
        for (int m = 1; m < UT_NUM_MODES; ++m) {
            if (want[m]) map_modes_refused = true;
            want[m] = false;
        }
        if (map_modes_refused)
            err << "utrench-replay: no --map given: only the standard mode runs; los-only, corrected and "
                   "probabilistic are reported with status no_map\n";
    }
    ut_solver_config cfg = ut_solver_config_default();
    cfg.modes = 0;
    for (int m = 0; m < UT_NUM_MODES; ++m)
        if (want[m]) cfg.modes |= UT_MODE_BIT(m);
    cfg.elevation_mask_deg = opt.elevation_mask_deg;
    sv->klob = opt.use_klobuchar ? in.store.klobuchar() : gnss::KlobucharParams{};
    const gnss::KlobucharParams &klob = sv->klob;
    cfg.klobuchar_valid = klob.valid ? 1 : 0;
    for (int i = 0; i < 4; ++i) {
        cfg.klobuchar_alpha[i] = klob.alpha[i];
        cfg.klobuchar_beta[i] = klob.beta[i];
    }
    if (!klob.valid && opt.use_klobuchar && !opt.quiet)
        err << "utrench-replay: no Klobuchar coefficients in the navigation headers: ionosphere not "
               "corrected, "
               "its variance is added instead\n";
    // With RTKLIB weights the iono variance is already inside each sigma_m.
    if (opt.weights == WeightModel::Rtklib) cfg.iono_sigma_m = 0.0;
    cfg.road_sigma_m = opt.road_sigma_m;  // a drive is a vehicle's; --set road_sigma_m overrides
    for (const auto &kv : opt.solver_settings) apply_solver_setting(kv.first, kv.second, &cfg, err);
    ut_solver *solver = nullptr;
    ut_status st = ut_solver_create(&cfg, sv->map.get(), &solver);
    if (st != UT_OK) {
        err << "utrench-replay: solver: " << ut_status_str(st) << "\n";
        return 1;
    }
    sv->solver.reset(solver);
    ut_solver_config boot_cfg = cfg;
    boot_cfg.modes = UT_MODE_BIT(UT_MODE_STANDARD);
    boot_cfg.elevation_mask_deg = 0.0;  // the rough fix may still be far away: do not mask on it
    ut_solver *boot = nullptr;
    st = ut_solver_create(&boot_cfg, nullptr, &boot);
    if (st != UT_OK) {
        err << "utrench-replay: solver: " << ut_status_str(st) << "\n";
        return 1;
    }
    sv->boot.reset(boot);
    return 0;
}

// One observation epoch's satellites into e (positions at transmission, corrected ranges,
// Doppler and carrier), their names, and the broadcast accuracy variance the RTKLIB weights
// use; satellites left out are counted in excluded by reason.
void fill_satellites(const Options &opt, const Inputs &in, const gnss::ObsEpoch &oe, ut_epoch &e,
                     std::vector<std::string> &sat_names, std::vector<double> &accuracy_var,
                     std::map<std::string, long> &excluded) {
    const gnss::EphemerisStore &store = in.store;
    for (const gnss::SatObservation &so : oe.sats) {
        ut_constellation c;
        if (!constellation_of(so.sat.system, &c)) {
            ++excluded["system_not_supported"];
            continue;
        }
        if (opt.systems.find(gnss::system_letter(so.sat.system)) == std::string::npos) {
            ++excluded["system_not_selected"];
            continue;
        }
        gnss::SatState s;
        double flight_s = 0.0;
        const gnss::EphemerisStatus es =
            gnss::state_at_transmission(store, so.sat, oe.time, so.pseudorange_m, &s, &flight_s);
        if (es != gnss::EphemerisStatus::Ok) {
            ++excluded[gnss::ephemeris_status_str(es)];
            continue;
        }
        if (e.num_satellites >= UT_MAX_SATELLITES) {
            ++excluded["more_than_max_satellites"];
            continue;
        }
        ut_satellite_obs &u = e.sats[e.num_satellites++];
        u.constellation = c;
        u.prn = so.sat.prn;
        if (c == UT_CONSTELLATION_QZSS) {
            // QZSS system time is kept aligned to GPST and its L1 C/A shares the GPS
            // receiver clock (RTKLIB does the same), so it is no constellation of its
            // own for the solver: QZSS PRN 193 + (n - 1) as a GPS satellite.
            u.constellation = UT_CONSTELLATION_GPS;
            u.prn = 192 + so.sat.prn;
        }
        // ut.h: position at transmission in the ECEF frame of that instant; the solver
        // applies the Earth rotation during the flight itself.
        for (int k = 0; k < 3; ++k) u.sat_ecef_m[k] = s.pos_ecef_m(k);
        u.pseudorange_m = so.pseudorange_m + kSpeedOfLight_m_s * (s.clock_bias_s - s.group_delay_s);
        u.sigma_m = std::numeric_limits<double>::quiet_NaN();
        u.cn0_dbhz = so.cn0_dbhz + opt.cn0_offset_db;
        u.iono_corrected = 0;  // the solver applies Klobuchar and Saastamoinen at the rough fix
        u.tropo_corrected = 0;
        // Doppler and carrier of the same signal: pseudorange rate -lambda D with the
        // satellite's clock drift removed as its bias is from the code; carrier lambda L.
        if (opt.use_doppler) {
            ut_satellite_motion &mo = e.motion[e.num_satellites - 1];
            const int channel = so.sat.system == System::Glonass ? s.glonass_channel : 0;
            const double lambda_m = kSpeedOfLight_m_s / gnss::reference_frequency_hz(so.sat.system, channel);
            if (std::isfinite(so.doppler_hz)) {
                mo.flags |= UT_MOTION_RANGE_RATE;
                mo.pseudorange_rate_mps = -lambda_m * so.doppler_hz + kSpeedOfLight_m_s * s.clock_drift_s_s;
                for (int k = 0; k < 3; ++k) mo.sat_velocity_ecef_mps[k] = s.vel_ecef_m_s(k);
            }
            if (std::isfinite(so.carrier_phase_cycles)) {
                mo.flags |= UT_MOTION_CARRIER;
                mo.carrier_range_m = lambda_m * so.carrier_phase_cycles;
                if (so.lli & 1) mo.flags |= UT_MOTION_CARRIER_RESET;
            }
        }
        sat_names.push_back(so.sat.str());
        double var_eph = 0.0;
        if (so.sat.system == System::Glonass) {
            var_eph = 25.0;  // RTKLIB ERREPH_GLO = 5 m
        } else {
            const gnss::KeplerEphemeris *k = nullptr;
            store.select(so.sat, oe.time, &k, nullptr);
            var_eph = k ? (so.sat.system == System::Galileo ? k->accuracy_m * k->accuracy_m
                                                            : ura_variance_m2(k->accuracy_m))
                        : 0.0;
        }
        accuracy_var.push_back(var_eph);
    }
}

// What the rough fix of the next epoch is made from: the last standard fixes.
struct RoughFixState {
    std::optional<Eigen::Vector3d> last_fix;
    GpsTime last_fix_time;
    std::deque<std::pair<GpsTime, Eigen::Vector3d>> history;  // recent standard fixes, for the heading
    long bootstraps = 0;
};

// The rough fix and the heading of epoch e.
void set_rough_fix(const Options &opt, const Inputs &in, const Solvers &sv, const gnss::ObsEpoch &oe,
                   RoughFixState &rs, ut_epoch &e, ut_result *result) {
    ut_solver *solver = sv.solver.get();
    ut_solver *boot = sv.boot.get();
    const gnss::ObsFile &obs = in.obs;
    auto &last_fix = rs.last_fix;
    auto &last_fix_time = rs.last_fix_time;
    auto &history = rs.history;
    long &bootstraps = rs.bootstraps;
    // Rough fix: the solver's prediction from its last solution if recent and moved by a
    // Doppler velocity, else the previous standard solution if recent, else a bootstrap.
    // (A prediction without a velocity only holds the last position: on the simulated
    // drives, which carry no Doppler, that made LOS-only and corrected worse than the
    // standard fix does; docs/calibration.md step 8.)
    ut_prediction pred;
    const bool predicted = opt.predicted_rough_fix &&
                           ut_solver_predict(solver, oe.time.week, oe.time.tow_s, &pred) == UT_OK &&
                           pred.age_s <= 10.0 && pred.has_velocity;
    const bool recent = last_fix && std::fabs(oe.time - last_fix_time) <= 10.0;
    if (predicted) {
        e.rough_lat_deg = pred.lat_deg;
        e.rough_lon_deg = pred.lon_deg;
        e.rough_height_m = std::clamp(pred.height_m, -5000.0, 50000.0);
    } else if (recent) {
        set_rough(&e, *last_fix);
    } else if (e.num_satellites >= 4) {
        ++bootstraps;
        Eigen::Vector3d x = centroid_start(e);
        const double approx_norm =
            Eigen::Vector3d(obs.header.approx_position_ecef_m[0], obs.header.approx_position_ecef_m[1],
                            obs.header.approx_position_ecef_m[2])
                .norm();
        if (approx_norm > 6.0e6 && approx_norm < 7.0e6)
            x = Eigen::Vector3d(obs.header.approx_position_ecef_m[0], obs.header.approx_position_ecef_m[1],
                                obs.header.approx_position_ecef_m[2]);
        for (int it = 0; it < 6; ++it) {
            set_rough(&e, x);
            ut_solve(boot, &e, result);
            const ut_solution &sol = result->solutions[UT_MODE_STANDARD];
            if (sol.status != UT_OK) break;
            const Eigen::Vector3d nx(sol.ecef_m[0], sol.ecef_m[1], sol.ecef_m[2]);
            const double step = (nx - x).norm();
            x = nx;
            if (step < 1.0) break;
        }
        set_rough(&e, x);
    } else {
        set_rough(&e, centroid_start(e));
    }
    // Heading: the prediction's (Doppler velocity), else from standard fixes at least
    // 1 s apart that moved more than 3 m.
    while (!history.empty() && oe.time - history.front().first > 3.0) history.pop_front();
    if (predicted && std::isfinite(pred.heading_deg)) {
        e.heading_deg = pred.heading_deg;
    } else if (!predicted && history.size() >= 2) {
        const auto &a = history.front();
        const auto &b = history.back();
        if (b.first - a.first >= 1.0) {
            const Geodetic g = ecef_to_geodetic(a.second);
            const Eigen::Vector3d d = ecef_to_enu_rotation(g.lat_rad, g.lon_rad) * (b.second - a.second);
            if (std::hypot(d(0), d(1)) > 3.0)
                e.heading_deg = wrap_360_deg(std::atan2(d(0), d(1)) * kDegPerRad);
        }
    }
}

// RTKLIB's single-point weights (pntpos varerr and its error terms) as each satellite's sigma_m.
void apply_rtklib_weights(const gnss::KlobucharParams &klob, const gnss::ObsEpoch &oe,
                          const std::vector<double> &accuracy_var, ut_epoch &e) {
    const Eigen::Vector3d rough = geodetic_to_ecef(
        Geodetic{e.rough_lat_deg * kRadPerDeg, e.rough_lon_deg * kRadPerDeg, e.rough_height_m});
    const Geodetic rg{e.rough_lat_deg * kRadPerDeg, e.rough_lon_deg * kRadPerDeg, e.rough_height_m};
    for (std::size_t i = 0; i < e.num_satellites; ++i) {
        ut_satellite_obs &u = e.sats[i];
        const AzEl ae =
            azimuth_elevation(rough, rg, Eigen::Vector3d(u.sat_ecef_m[0], u.sat_ecef_m[1], u.sat_ecef_m[2]));
        const double sin_el = std::max(std::sin(ae.elevation_rad), 0.01);
        const double fact = u.constellation == UT_CONSTELLATION_GLONASS ? 1.5 : 1.0;
        // pntpos varerr(): 100^2 * (0.003^2 + 0.003^2 / sin el) (sic: sin, not sin^2).
        const double var_code = fact * fact * 1e4 * (9e-6 + 9e-6 / sin_el);
        double iono = klob.valid ? gnss::klobuchar_delay_m(klob, oe.time, rg.lat_rad, rg.lon_rad,
                                                           ae.azimuth_rad, ae.elevation_rad)
                                 : 0.0;
        if (u.constellation == UT_CONSTELLATION_GLONASS || u.constellation == UT_CONSTELLATION_BEIDOU) {
            const double f = gnss::reference_frequency_hz(
                u.constellation == UT_CONSTELLATION_GLONASS ? System::Glonass : System::Beidou);
            iono *= (1575.42e6 / f) * (1575.42e6 / f);
        }
        // RTKLIB: (0.5 * Klobuchar)^2 when corrected, ERR_ION^2 = (5 m)^2 when not.
        const double var_iono = klob.valid ? (0.5 * iono) * (0.5 * iono) : 25.0;
        const double var_tropo = (0.3 / (sin_el + 0.1)) * (0.3 / (sin_el + 0.1));
        u.sigma_m = std::sqrt(var_code + accuracy_var[i] + 0.09 + var_iono + var_tropo);
    }
}

// Per-mode statistics and tracks of the run.
struct ModeRecords {
    ModeStats stats[UT_NUM_MODES];
    std::vector<TrackPoint> tracks[UT_NUM_MODES];
};

// One epochs.csv row per requested mode, and the mode's statistics and track.
void write_mode_rows(const Solvers &sv, const ut_result &r, const gnss::ObsEpoch &oe,
                     const std::optional<Eigen::Vector3d> &truth_pos, const std::string &week_s,
                     const std::string &tow_s, std::ostream &ecsv, ModeRecords &rec) {
    const bool *requested = sv.requested;
    const bool *want = sv.want;
    ModeStats *stats = rec.stats;
    std::vector<TrackPoint> *tracks = rec.tracks;
    for (int m = 0; m < UT_NUM_MODES; ++m) {
        if (!requested[m]) continue;
        ModeStats &ms = stats[m];
        ++ms.epochs;
        const ut_solution &sol = r.solutions[m];
        const ut_status mst = want[m] ? sol.status : UT_ERR_NO_MAP;
        ecsv << week_s << ',' << tow_s << ',' << kModeNames[m] << ',' << status_token(mst);
        if (mst == UT_ERR_INTEGRITY_FAILED) ++ms.integrity_failed;
        if (mst == UT_ERR_INTEGRITY_UNAVAILABLE) ++ms.integrity_unavailable;
        if (mst != UT_OK) {
            ecsv << ",,,,,,,,,,,,,,,,,,,,,,,,\n";
            continue;
        }
        ms.fde_exclusions += sol.integrity.num_excluded;
        ++ms.solved;
        double err_enu[3] = {NAN, NAN, NAN}, err_h = NAN, err_3d = NAN;
        if (truth_pos) {
            const Geodetic tg = ecef_to_geodetic(*truth_pos);
            const Eigen::Vector3d d =
                ecef_to_enu_rotation(tg.lat_rad, tg.lon_rad) *
                (Eigen::Vector3d(sol.ecef_m[0], sol.ecef_m[1], sol.ecef_m[2]) - *truth_pos);
            for (int k = 0; k < 3; ++k) err_enu[k] = d(k);
            err_h = std::hypot(d(0), d(1));
            err_3d = d.norm();
            ms.err_h_m.push_back(err_h);
            ms.err_3d_m.push_back(err_3d);
            const double pls[5] = {sol.hpl_m, sol.vpl_m, sol.utpl_h_m, sol.utpl_v_m, sol.utpl_3d_m};
            ms.add_bounds(pls, err_h, err_enu[2], err_3d);
        }
        const bool street = m != UT_MODE_STANDARD && r.has_street;
        ecsv << ',' << fmt(sol.lat_deg, 9) << ',' << fmt(sol.lon_deg, 9) << ',' << fmt(sol.height_m, 3) << ','
             << sol.num_used << ',' << fmt(sol.hpl_m, 3) << ',' << fmt(sol.vpl_m, 3) << ','
             << fmt(sol.utpl_3d_m, 3) << ',' << fmt(sol.utpl_h_m, 3) << ',' << fmt(sol.utpl_v_m, 3) << ','
             << (street ? std::to_string(r.street.arc_id) : std::string()) << ',' << fmt(err_enu[0], 3) << ','
             << fmt(err_enu[1], 3) << ',' << fmt(err_enu[2], 3) << ',' << fmt(err_h, 3) << ','
             << fmt(err_3d, 3) << ',' << fmt(sol.hpl_classic_m, 3) << ',' << sol.integrity.test_passed << ','
             << fmt(sol.integrity.test_statistic, 3) << ',' << fmt(sol.integrity.test_threshold, 3) << ','
             << sol.integrity.num_excluded << ',' << fmt(r.velocity_enu_mps[0], 3) << ','
             << fmt(r.velocity_enu_mps[1], 3) << ',' << fmt(r.velocity_enu_mps[2], 3) << ','
             << fmt(r.velocity_sigma_h_mps, 3) << '\n';
        tracks[m].push_back(TrackPoint{oe.time, sol.lat_deg, sol.lon_deg, sol.height_m, sol.num_used,
                                       sol.hpl_m, sol.utpl_h_m, err_h});
    }
}

// One satellites.csv row per satellite of the epoch.
void write_satellite_rows(const ut_epoch &e, const ut_result &r, const std::vector<std::string> &sat_names,
                          const std::string &week_s, const std::string &tow_s, std::ostream &scsv) {
    const ut_solution &std_sol = r.solutions[UT_MODE_STANDARD];
    const bool filled = r.num_satellites == e.num_satellites;
    for (std::size_t i = 0; i < e.num_satellites; ++i) {
        const ut_sat_result *sr = filled ? &r.sats[i] : nullptr;
        scsv << week_s << ',' << tow_s << ',' << sat_names[i] << ',';
        if (sr)
            scsv << fmt(sr->azimuth_deg, 2) << ',' << fmt(sr->elevation_deg, 2);
        else
            scsv << ',';
        scsv << ',' << fmt(e.sats[i].cn0_dbhz, 1) << ',';
        if (sr && r.has_street) {
            scsv << path_token(sr->classification.path) << ',' << fmt(sr->prob_los, 4) << ','
                 << fmt(sr->prob_one_reflection, 4) << ',' << fmt(sr->prob_two_reflections, 4) << ','
                 << fmt(sr->expected_extra_path_m, 3);
        } else {
            scsv << "none,,,,";
        }
        scsv << ',' << (sr && std_sol.status == UT_OK && sr->use[UT_MODE_STANDARD] == UT_SAT_USED ? 1 : 0)
             << ',' << (sr && r.has_street ? fmt(sr->prob_blocked, 4) : std::string()) << ','
             << (sr ? fmt(sr->cn0_los_reference_dbhz, 2) : std::string()) << '\n';
    }
}

// What the summary says of the run besides the modes.
struct RunFacts {
    std::size_t total = 0;
    long truth_epochs = 0;
    long bootstraps = 0;
    bool track_streets = false;
    long street_switches = 0;
    std::map<std::string, long> excluded;  // reason -> satellite-epochs not given to the solver
};

// summary.json and summary.csv into dir, the mode table on out. False when a file could not
// be written.
bool write_summary(const Options &opt, const Inputs &in, const Solvers &sv, const RunFacts &f,
                   const ModeRecords &rec, const std::string &dir, std::ostream &out) {
    const bool *requested = sv.requested;
    const bool *want = sv.want;
    const ModeStats *stats = rec.stats;
    const gnss::KlobucharParams &klob = sv.klob;
    const std::size_t total = f.total;
    const long truth_epochs = f.truth_epochs, bootstraps = f.bootstraps;
    const bool track_streets = f.track_streets;
    const auto &excluded = f.excluded;
    const gnss::Diagnostics &obs_diag = in.obs_diag;
    const std::size_t nav_warnings = in.nav_warnings, truth_warnings = in.truth_warnings;
    // ---- summary ----
    AtomicFile sj(dir + "summary.json");
    AtomicFile sc(dir + "summary.csv");
    std::ostream &js = sj.stream();
    std::ostream &cs = sc.stream();
    cs << "mode,epochs,solved,availability,h50_m,h68_m,h95_m,hmax_m,e3d50_m,e3d68_m,e3d95_m,e3dmax_m,"
          "hpl_fail,vpl_fail,utpl_h_fail,utpl_v_fail,utpl_3d_fail,hpl_below_al,utpl_h_below_al,hpl_hmi,"
          "utpl_h_hmi,max_err_h_ok_m,fde_exclusions,integrity_failed,integrity_unavailable\n";
    js << "{\n  \"obs\": \"" << opt.obs_path << "\",\n  \"epochs\": " << total
       << ",\n  \"epochs_with_truth\": " << truth_epochs << ",\n  \"rough_fix_bootstraps\": " << bootstraps
       << ",\n  \"street_tracking\": " << (track_streets ? "true" : "false")
       << ",\n  \"street_switches\": " << f.street_switches
       << ",\n  \"elevation_mask_deg\": " << opt.elevation_mask_deg << ",\n  \"weights\": \""
       << (opt.weights == WeightModel::Rtklib ? "rtklib" : "sdk")
       << "\",\n  \"klobuchar\": " << (klob.valid ? "true" : "false")
       << ",\n  \"warnings\": {\"obs\": " << obs_diag.warning_count << ", \"nav\": " << nav_warnings
       << ", \"truth\": " << truth_warnings << "},\n  \"satellite_epochs_not_used\": {";
    bool first = true;
    for (const auto &kv : excluded) {
        js << (first ? "" : ", ") << "\"" << kv.first << "\": " << kv.second;
        first = false;
    }
    js << "},\n  \"modes\": {";
    first = true;
    if (!opt.quiet)
        out << "mode            epochs  solved  avail   h50    h68    h95    hmax  (m, against truth)\n";
    for (int m = 0; m < UT_NUM_MODES; ++m) {
        if (!requested[m]) continue;
        const ModeStats &ms = stats[m];
        const double avail =
            ms.epochs ? static_cast<double>(ms.solved) / static_cast<double>(ms.epochs) : NAN;
        const double h[4] = {percentile(ms.err_h_m, 50), percentile(ms.err_h_m, 68),
                             percentile(ms.err_h_m, 95), percentile(ms.err_h_m, 100)};
        const double e3[4] = {percentile(ms.err_3d_m, 50), percentile(ms.err_3d_m, 68),
                              percentile(ms.err_3d_m, 95), percentile(ms.err_3d_m, 100)};
        double fail[5];
        for (int k = 0; k < 5; ++k)
            fail[k] = ms.bounded_checks[k] ? static_cast<double>(ms.bound_failures[k]) /
                                                 static_cast<double>(ms.bounded_checks[k])
                                           : NAN;
        cs << kModeNames[m] << ',' << ms.epochs << ',' << ms.solved << ',' << fmt(avail, 4);
        for (double v : h) cs << ',' << fmt(v, 3);
        for (double v : e3) cs << ',' << fmt(v, 3);
        for (double v : fail) cs << ',' << fmt(v, 4);
        // At the alert limit: the share of checked epochs with the PL below it, and the
        // hazardous ones (error at or beyond the limit while the PL says it is not).
        auto share = [](long a, long b) { return b ? static_cast<double>(a) / static_cast<double>(b) : NAN; };
        cs << ',' << fmt(share(ms.pl_below_alert[0], ms.bounded_checks[0]), 4) << ','
           << fmt(share(ms.pl_below_alert[2], ms.bounded_checks[2]), 4) << ',' << ms.hazardous[0] << ','
           << ms.hazardous[2] << ',' << fmt(ms.err_h_m.empty() ? NAN : ms.max_error_h_ok_m, 3) << ','
           << ms.fde_exclusions << ',' << ms.integrity_failed << ',' << ms.integrity_unavailable;
        cs << '\n';
        js << (first ? "\n" : ",\n") << "    \"" << kModeNames[m] << "\": {\"epochs\": " << ms.epochs
           << ", \"solved\": " << ms.solved << ", \"availability\": " << json_num(avail, 4)
           << ", \"status_note\": \"" << (want[m] ? "" : "no map: mode not run") << "\""
           << ", \"h50_m\": " << json_num(h[0], 3) << ", \"h68_m\": " << json_num(h[1], 3)
           << ", \"h95_m\": " << json_num(h[2], 3) << ", \"hmax_m\": " << json_num(h[3], 3)
           << ", \"e3d50_m\": " << json_num(e3[0], 3) << ", \"e3d68_m\": " << json_num(e3[1], 3)
           << ", \"e3d95_m\": " << json_num(e3[2], 3) << ", \"e3dmax_m\": " << json_num(e3[3], 3)
           << ", \"pl_failure_share\": {\"hpl\": " << json_num(fail[0], 4)
           << ", \"vpl\": " << json_num(fail[1], 4) << ", \"utpl_h\": " << json_num(fail[2], 4)
           << ", \"utpl_v\": " << json_num(fail[3], 4) << ", \"utpl_3d\": " << json_num(fail[4], 4) << "}"
           << ", \"alert_limit_m\": " << json_num(ms.alert_limit_m, 1)
           << ", \"hazardous_epochs\": {\"hpl\": " << ms.hazardous[0] << ", \"utpl_h\": " << ms.hazardous[2]
           << "}, \"fde_exclusions\": " << ms.fde_exclusions
           << ", \"integrity_failed\": " << ms.integrity_failed
           << ", \"integrity_unavailable\": " << ms.integrity_unavailable << "}";
        first = false;
        if (!opt.quiet) {
            char line[200];
            std::snprintf(line, sizeof line, "%-15s %6ld  %6ld  %5.1f%% %6s %6s %6s %6s%s\n", kModeNames[m],
                          ms.epochs, ms.solved, 100.0 * (std::isfinite(avail) ? avail : 0.0),
                          fmt(h[0], 1).c_str(), fmt(h[1], 1).c_str(), fmt(h[2], 1).c_str(),
                          fmt(h[3], 1).c_str(), want[m] ? "" : "  (no map)");
            out << line;
        }
    }
    js << "\n  }\n}\n";

    return sj.commit() && sc.commit();
}

// track_MODE.geojson per requested mode and tracks.kml (with the truth) into dir. False when a
// file could not be written.
bool write_tracks(const Inputs &in, const Solvers &sv, const ModeRecords &rec, const std::string &dir) {
    const bool *requested = sv.requested;
    const std::vector<TrackPoint> *tracks = rec.tracks;
    const gnss::Truth &truth = in.truth;
    const gnss::ObsFile &obs = in.obs;
    bool ok = true;
    for (int m = 0; m < UT_NUM_MODES && ok; ++m) {
        if (!requested[m]) continue;
        AtomicFile g(dir + "track_" + kModeNames[m] + ".geojson");
        std::ostream &gs = g.stream();
        gs << "{\"type\": \"FeatureCollection\", \"features\": [\n";
        gs << "{\"type\": \"Feature\", \"properties\": {\"mode\": \"" << kModeNames[m]
           << "\", \"kind\": \"track\"}, \"geometry\": {\"type\": \"LineString\", \"coordinates\": [";
        for (std::size_t i = 0; i < tracks[m].size(); ++i) {
            const TrackPoint &p = tracks[m][i];
            gs << (i ? "," : "") << "[" << fmt(p.lon_deg, 9) << "," << fmt(p.lat_deg, 9) << ","
               << fmt(p.height_m, 2) << "]";
        }
        gs << "]}}";
        for (const TrackPoint &p : tracks[m]) {
            gs << ",\n{\"type\": \"Feature\", \"properties\": {\"gps_week\": " << p.t.week
               << ", \"tow_s\": " << fmt(p.t.tow_s, 3) << ", \"num_used\": " << p.num_used
               << ", \"hpl_m\": " << json_num(p.hpl_m, 2) << ", \"utpl_h_m\": " << json_num(p.utpl_h_m, 2)
               << ", \"err_h_m\": " << json_num(p.err_h_m, 2) << "}, \"geometry\": {\"type\": \"Point\", "
               << "\"coordinates\": [" << fmt(p.lon_deg, 9) << "," << fmt(p.lat_deg, 9) << ","
               << fmt(p.height_m, 2) << "]}}";
        }
        gs << "\n]}\n";
        ok = g.commit();
    }
    if (ok) {
        AtomicFile k(dir + "tracks.kml");
        std::ostream &ks = k.stream();
        const char *colours[UT_NUM_MODES] = {"ff0000ff", "ff00ffff", "ffff00ff", "ffff0000"};
        ks << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<kml xmlns=\"http://www.opengis.net/kml/2.2\">\n"
              "<Document><name>utrench-replay</name>\n";
        for (int m = 0; m < UT_NUM_MODES; ++m) {
            if (!requested[m]) continue;
            ks << "<Style id=\"" << kModeNames[m] << "\"><LineStyle><color>" << colours[m]
               << "</color><width>2</width></LineStyle></Style>\n";
        }
        ks << "<Style id=\"truth\"><LineStyle><color>ff00ff00</color><width>3</width></LineStyle></Style>\n";
        auto line = [&](const std::string &name, const std::string &style,
                        const std::vector<TrackPoint> &pts) {
            ks << "<Placemark><name>" << name << "</name><styleUrl>#" << style
               << "</styleUrl><LineString><tessellate>1</tessellate><coordinates>\n";
            for (const TrackPoint &p : pts)
                ks << fmt(p.lon_deg, 9) << "," << fmt(p.lat_deg, 9) << "," << fmt(p.height_m, 2) << "\n";
            ks << "</coordinates></LineString></Placemark>\n";
        };
        for (int m = 0; m < UT_NUM_MODES; ++m)
            if (requested[m]) line(kModeNames[m], kModeNames[m], tracks[m]);
        if (!truth.samples.empty()) {
            std::vector<TrackPoint> tp;
            const GpsTime t0 = obs.epochs.front().time, t1 = obs.epochs.back().time;
            for (const auto &s : truth.samples) {
                if (s.time - t0 < -1.0 || s.time - t1 > 1.0) continue;
                const Geodetic g = ecef_to_geodetic(s.ecef_m);
                tp.push_back(TrackPoint{s.time, g.lat_rad * kDegPerRad, g.lon_rad * kDegPerRad, g.height_m, 0,
                                        NAN, NAN, NAN});
            }
            line("truth", "truth", tp);
        }
        ks << "</Document>\n</kml>\n";
        ok = k.commit();
    }
    return ok;
}

}  // namespace

int run(const Options &opt, std::ostream &out, std::ostream &err) {
    // An output folder that will be refused is said before minutes of work, not after.
    if (const std::string e = ut::io::check_output_dir(opt.out_dir); !e.empty()) {
        err << "utrench-replay: " << e << "\n";
        return 2;
    }
    Inputs in;
    if (const int rc = load_inputs(opt, err, &in); rc != 0) return rc;
    Solvers sv;
    if (const int rc = make_solvers(opt, in, err, &sv); rc != 0) return rc;
    ut_map *map = sv.map.get();
    ut_solver *solver = sv.solver.get();
    const bool *want = sv.want;

    // ---- outputs ----
    // Everything goes into a temp folder put in place at the end, so that a reader (or a
    // second run into the same folder) never sees files of two runs mixed.
    ut::io::AtomicDir out_folder;
    if (const std::string e = out_folder.open(opt.out_dir); !e.empty()) {
        err << "utrench-replay: " << e << "\n";
        return 2;
    }
    const std::string dir = out_folder.temp_path() + "/";
    AtomicFile epochs_csv(dir + "epochs.csv");
    AtomicFile sats_csv(dir + "satellites.csv");
    if (!epochs_csv.ok() || !sats_csv.ok()) {
        err << "utrench-replay: cannot write into " << opt.out_dir << ": " << std::strerror(errno) << "\n";
        return 2;
    }
    std::ostream &ecsv = epochs_csv.stream();
    std::ostream &scsv = sats_csv.stream();
    ecsv << "gps_week,tow_s,mode,status,lat_deg,lon_deg,height_m,num_used,hpl_m,vpl_m,utpl_3d_m,utpl_h_m,"
            "utpl_v_m,"
            "arc_id,err_e_m,err_n_m,err_u_m,err_h_m,err_3d_m,hpl_classic_m,test_passed,test_statistic,"
            "test_threshold,fde_excluded,vel_e_mps,vel_n_mps,vel_u_mps,vel_sigma_h_mps\n";
    scsv << "gps_week,tow_s,sat,az_deg,el_deg,cn0_dbhz,trench_path,p_los,p_one,p_two,extra_path_m,used_"
            "standard,p_blocked,cn0_ref_dbhz\n";

    // ---- the epochs ----
    auto epoch = std::make_unique<ut_epoch>();
    auto result = std::make_unique<ut_result>();
    ModeRecords rec;
    RunFacts facts;
    RoughFixState rough;
    const bool show_progress = opt.progress && !opt.quiet && isatty(STDERR_FILENO);
    int last_percent = -1;
    const std::size_t total = in.obs.epochs.size();
    facts.total = total;
    // The probabilistic log-likelihood compares candidates best (every satellite has a row).
    facts.track_streets = opt.street_tracking && map != nullptr && (want[1] || want[2] || want[3]);
    const ut_mode score_mode = want[UT_MODE_PROBABILISTIC] ? UT_MODE_PROBABILISTIC
                               : want[UT_MODE_CORRECTED]   ? UT_MODE_CORRECTED
                                                           : UT_MODE_LOS_ONLY;
    StreetTracker tracker;
    std::vector<std::string> sat_names;

    for (std::size_t ei = 0; ei < total; ++ei) {
        const gnss::ObsEpoch &oe = in.obs.epochs[ei];
        ut_epoch &e = *epoch;
        ut_epoch_init(&e, sizeof e);
        e.gps_week = oe.time.week;
        e.tow_s = oe.time.tow_s;
        e.heading_deg = std::numeric_limits<double>::quiet_NaN();
        e.num_satellites = 0;
        sat_names.clear();
        std::vector<double> accuracy_var;  // per satellite, for the RTKLIB weights
        fill_satellites(opt, in, oe, e, sat_names, accuracy_var, facts.excluded);
        set_rough_fix(opt, in, sv, oe, rough, e, result.get());
        if (opt.weights == WeightModel::Rtklib) apply_rtklib_weights(sv.klob, oe, accuracy_var, e);

        std::memset(result.get(), 0, sizeof(ut_result));
        if (facts.track_streets)
            tracker.solve(map, solver, score_mode, &e, result.get());
        else
            ut_solve(solver, &e, result.get());
        const ut_result &r = *result;
        const ut_solution &std_sol = r.solutions[UT_MODE_STANDARD];
        if (std_sol.status == UT_OK) {
            rough.last_fix = Eigen::Vector3d(std_sol.ecef_m[0], std_sol.ecef_m[1], std_sol.ecef_m[2]);
            rough.last_fix_time = oe.time;
            rough.history.emplace_back(oe.time, *rough.last_fix);
        }
        const std::optional<Eigen::Vector3d> truth_pos =
            in.truth.samples.empty() ? std::nullopt : in.truth.position_at(oe.time);
        if (truth_pos) ++facts.truth_epochs;
        const std::string week_s = std::to_string(oe.time.week);
        const std::string tow_s = fmt(oe.time.tow_s, 3);
        write_mode_rows(sv, r, oe, truth_pos, week_s, tow_s, ecsv, rec);
        write_satellite_rows(e, r, sat_names, week_s, tow_s, scsv);
        if (show_progress) {
            const int pc = static_cast<int>(100 * (ei + 1) / total);
            if (pc != last_percent || ei + 1 == total) progress_bar(ei + 1, total);
            last_percent = pc;
        }
    }

    if (!epochs_csv.commit() || !sats_csv.commit()) {
        err << "utrench-replay: writing " << opt.out_dir << " failed: " << std::strerror(errno) << "\n";
        return 2;
    }
    facts.bootstraps = rough.bootstraps;
    facts.street_switches = tracker.switches();
    const bool ok = write_summary(opt, in, sv, facts, rec, dir, out) && write_tracks(in, sv, rec, dir);
    if (!ok) {
        err << "utrench-replay: writing " << opt.out_dir << " failed: " << std::strerror(errno) << "\n";
        return 2;
    }
    if (const std::string e = out_folder.commit(); !e.empty()) {
        err << "utrench-replay: " << e << "\n";
        return 2;
    }
    long solved_any = 0;
    for (int m = 0; m < UT_NUM_MODES; ++m) solved_any += rec.stats[m].solved;
    if (solved_any == 0) {
        err << "utrench-replay: no epoch was solved in any mode\n";
        return 1;
    }
    return 0;
}

}  // namespace ut::replay
