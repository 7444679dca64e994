#include "replay_data.hpp"

#include <cmath>
#include <stdexcept>

#include "table_io.hpp"

namespace ut_report {

bool valid_mode_name(const std::string &mode) {
    if (mode.empty() || mode.size() > 40) return false;
    const auto letter = [](char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z'); };
    if (!letter(mode[0])) return false;
    for (const char c : mode)
        if (!letter(c) && !(c >= '0' && c <= '9') && c != '-' && c != '_' && c != '.') return false;
    return true;
}

std::string EpochRejects::summary() const {
    if (total() == 0) return "";
    std::string s = std::to_string(total()) + " rows dropped (";
    std::string sep;
    if (bad_mode) s += std::to_string(bad_mode) + " with an invalid mode name", sep = ", ";
    if (bad_value) s += sep + std::to_string(bad_value) + " with a negative or implausible (> 1e7 m) value", sep = ", ";
    if (bad_time) s += sep + std::to_string(bad_time) + " with an invalid GPS week or time of week";
    return s + "), first: " + first;
}

namespace {

bool plausible_or_empty(double v_m) {
    return std::isnan(v_m) || (v_m >= 0.0 && v_m <= kMaxPlausibleM);
}

}  // namespace

std::vector<EpochRecord> load_epochs(const std::string &epochs_csv_path, EpochRejects *rejects) {
    EpochRejects local;
    EpochRejects &rej = rejects ? *rejects : local;
    const CsvTable t = CsvTable::read(epochs_csv_path);
    const std::size_t c_week = t.column("gps_week"), c_tow = t.column("tow_s"), c_mode = t.column("mode"),
                      c_status = t.column("status"), c_hpl = t.column("hpl_m"), c_vpl = t.column("vpl_m"),
                      c_u3 = t.column("utpl_3d_m"), c_uh = t.column("utpl_h_m"), c_uv = t.column("utpl_v_m"),
                      c_eh = t.column("err_h_m"), c_eu = t.column("err_u_m"), c_e3 = t.column("err_3d_m");
    // Replays before fault detection and exclusion have no such column.
    const bool has_fde = t.has_column("fde_excluded");
    const std::size_t c_fde = has_fde ? t.column("fde_excluded") : 0;
    std::vector<EpochRecord> out;
    out.reserve(t.row_count());
    for (std::size_t r = 0; r < t.row_count(); ++r) {
        EpochRecord e;
        const double week = t.number(r, c_week);
        e.gps_week = std::isfinite(week) ? static_cast<int>(week) : 0;
        e.tow_s = t.number(r, c_tow);
        e.mode = t.text(r, c_mode);
        e.status = t.text(r, c_status);
        e.hpl_m = t.number(r, c_hpl);
        e.vpl_m = t.number(r, c_vpl);
        e.utpl_3d_m = t.number(r, c_u3);
        e.utpl_h_m = t.number(r, c_uh);
        e.utpl_v_m = t.number(r, c_uv);
        e.err_h_m = t.number(r, c_eh);
        e.err_u_m = t.number(r, c_eu);
        e.err_3d_m = t.number(r, c_e3);
        if (has_fde) {
            const double excluded = t.number(r, c_fde);
            e.fde_excluded = excluded >= 0.0 && excluded <= 64.0 ? static_cast<int>(excluded) : 0;
        }
        const std::string where = epochs_csv_path + " row " + std::to_string(r + 2);
        long long *reason = nullptr;
        if (!valid_mode_name(e.mode)) {
            reason = &rej.bad_mode;
        } else if (!(week >= 0.0 && week < 10000.0) || !(e.tow_s >= 0.0 && e.tow_s < 604800.0)) {
            reason = &rej.bad_time;
        } else {
            const double up = std::isnan(e.err_u_m) ? e.err_u_m : std::fabs(e.err_u_m);
            for (const double v : {e.hpl_m, e.vpl_m, e.utpl_3d_m, e.utpl_h_m, e.utpl_v_m, e.err_h_m, up, e.err_3d_m})
                if (!plausible_or_empty(v)) reason = &rej.bad_value;
        }
        if (reason) {
            if (rej.total() == 0) rej.first = where + " (mode '" + e.mode + "')";
            ++*reason;
            continue;
        }
        out.push_back(std::move(e));
    }
    return out;
}

bool parse_component(const std::string &word, ErrorComponent *out) {
    if (word == "horizontal" || word == "h")
        *out = ErrorComponent::kHorizontal;
    else if (word == "vertical" || word == "v")
        *out = ErrorComponent::kVertical;
    else if (word == "3d")
        *out = ErrorComponent::k3d;
    else
        return false;
    return true;
}

bool parse_pl_kind(const std::string &word, PlKind *out) {
    if (word == "hpl")
        *out = PlKind::kHpl;
    else if (word == "vpl")
        *out = PlKind::kVpl;
    else if (word == "utpl_h")
        *out = PlKind::kUtplH;
    else if (word == "utpl_v")
        *out = PlKind::kUtplV;
    else if (word == "utpl_3d")
        *out = PlKind::kUtpl3d;
    else
        return false;
    return true;
}

const char *component_word(ErrorComponent c) {
    switch (c) {
        case ErrorComponent::kHorizontal:
            return "horizontal";
        case ErrorComponent::kVertical:
            return "vertical";
        case ErrorComponent::k3d:
            return "3d";
    }
    return "?";
}

const char *pl_column(PlKind k) {
    switch (k) {
        case PlKind::kHpl:
            return "hpl_m";
        case PlKind::kVpl:
            return "vpl_m";
        case PlKind::kUtplH:
            return "utpl_h_m";
        case PlKind::kUtplV:
            return "utpl_v_m";
        case PlKind::kUtpl3d:
            return "utpl_3d_m";
    }
    return "?";
}

const char *pl_word(PlKind k) {
    switch (k) {
        case PlKind::kHpl:
            return "hpl";
        case PlKind::kVpl:
            return "vpl";
        case PlKind::kUtplH:
            return "utpl_h";
        case PlKind::kUtplV:
            return "utpl_v";
        case PlKind::kUtpl3d:
            return "utpl_3d";
    }
    return "?";
}

PlKind default_pl(ErrorComponent c) {
    switch (c) {
        case ErrorComponent::kHorizontal:
            return PlKind::kHpl;
        case ErrorComponent::kVertical:
            return PlKind::kVpl;
        case ErrorComponent::k3d:
            return PlKind::kUtpl3d;
    }
    return PlKind::kHpl;
}

double default_alert_limit_m(ErrorComponent c) {
    return c == ErrorComponent::kHorizontal ? 40.0 : 50.0;
}

double component_error_m(const EpochRecord &e, ErrorComponent c) {
    switch (c) {
        case ErrorComponent::kHorizontal:
            return e.err_h_m;
        case ErrorComponent::kVertical:
            return std::fabs(e.err_u_m);
        case ErrorComponent::k3d:
            return e.err_3d_m;
    }
    return std::nan("");
}

double pl_value_m(const EpochRecord &e, PlKind k) {
    switch (k) {
        case PlKind::kHpl:
            return e.hpl_m;
        case PlKind::kVpl:
            return e.vpl_m;
        case PlKind::kUtplH:
            return e.utpl_h_m;
        case PlKind::kUtplV:
            return e.utpl_v_m;
        case PlKind::kUtpl3d:
            return e.utpl_3d_m;
    }
    return std::nan("");
}

PairSelection select_pairs(const std::vector<EpochRecord> &epochs, const std::string &mode, ErrorComponent c,
                           PlKind k) {
    PairSelection s;
    for (const EpochRecord &e : epochs) {
        if (e.mode != mode) continue;
        ++s.mode_epochs;
        if (!e.solved()) {
            ++s.no_solution;
            continue;
        }
        const double err = component_error_m(e, c), pl = pl_value_m(e, k);
        if (!std::isfinite(err) || !std::isfinite(pl)) {
            ++s.missing_value;
            continue;
        }
        s.pairs.push_back({err, pl});
    }
    return s;
}

}  // namespace ut_report
