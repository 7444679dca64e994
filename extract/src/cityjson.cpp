#include "cityjson.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <cctype>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "urbantrench/extract/layers.hpp"

namespace ut {
namespace extract {

namespace {

using json = nlohmann::json;

struct Vertices {
    std::vector<Model3dPoint> points;
};

// "https://www.opengis.net/def/crs/EPSG/0/7415" (1.1, 2.0) or "urn:ogc:def:crs:EPSG::7415"
// (1.0) as "EPSG:7415": the digits after the last '/' or ':' of a name that mentions EPSG;
// anything else as written.
std::string srs_of(const std::string &reference) {
    std::string r = reference;
    while (!r.empty() && std::isspace(static_cast<unsigned char>(r.back()))) r.pop_back();
    const size_t cut = r.find_last_of("/:");
    if (r.find("EPSG") == std::string::npos || cut == std::string::npos || cut + 1 == r.size()) return reference;
    const std::string code = r.substr(cut + 1);
    for (char c : code)
        if (!std::isdigit(static_cast<unsigned char>(c))) return reference;
    return "EPSG:" + code;
}

// The level of detail as a number ("2.2" -> 2.2, 2 -> 2); NaN when absent or odd.
double lod_of(const json &g) {
    const auto it = g.find("lod");
    if (it == g.end()) return NAN;
    if (it->is_number()) return it->get<double>();
    if (it->is_string()) {
        char *end = nullptr;
        const std::string s = it->get<std::string>();
        const double v = std::strtod(s.c_str(), &end);
        return end != s.c_str() ? v : NAN;
    }
    return NAN;
}

struct GeometryReader {
    const Vertices &vertices;
    long bad_rings = 0;

    // One surface: [ring][vertex index]; its exterior ring goes to the group of its semantic.
    void surface(const json &rings, const json *semantic_type, Model3dSurfaces &s) {
        if (!rings.is_array() || rings.empty() || !rings[0].is_array()) {
            ++bad_rings;
            return;
        }
        Model3dRing ring;
        for (const json &index : rings[0]) {
            if (!index.is_number_integer() || index.get<long long>() < 0 ||
                index.get<long long>() >= static_cast<long long>(vertices.points.size())) {
                ++bad_rings;
                return;
            }
            ring.push_back(vertices.points[static_cast<size_t>(index.get<long long>())]);
        }
        if (ring.size() < 3) {
            ++bad_rings;
            return;
        }
        const std::string type =
            semantic_type && semantic_type->is_string() ? semantic_type->get<std::string>() : "";
        if (type == "GroundSurface")
            s.ground.push_back(std::move(ring));
        else if (type == "RoofSurface")
            s.roof.push_back(std::move(ring));
        else if (type == "WallSurface" || type == "ClosureSurface")
            s.wall.push_back(std::move(ring));
        else
            s.solid.push_back(std::move(ring));
    }

    // The semantic surface type of values[...] (an index into surfaces, or null).
    static const json *semantic(const json *surfaces, const json *value) {
        if (!surfaces || !value || !value->is_number_integer()) return nullptr;
        const long long k = value->get<long long>();
        if (k < 0 || k >= static_cast<long long>(surfaces->size())) return nullptr;
        const json &surf = (*surfaces)[static_cast<size_t>(k)];
        const auto it = surf.find("type");
        return it == surf.end() ? nullptr : &*it;
    }

    // boundaries nested `depth` levels above the surfaces (0: MultiSurface, 1: Solid,
    // 2: MultiSolid), with the matching nesting of semantic values.
    void nested(const json &boundaries, const json *values, const json *surfaces, int depth,
                Model3dSurfaces &s) {
        if (!boundaries.is_array()) {
            ++bad_rings;
            return;
        }
        for (size_t i = 0; i < boundaries.size(); ++i) {
            const json *v = values && values->is_array() && i < values->size() ? &(*values)[i] : nullptr;
            if (depth == 0)
                surface(boundaries[i], semantic(surfaces, v), s);
            else
                nested(boundaries[i], v, surfaces, depth - 1, s);
        }
    }

    void geometry(const json &g, Model3dSurfaces &s) {
        const std::string type = g.value("type", "");
        int depth = -1;
        if (type == "MultiSurface" || type == "CompositeSurface") depth = 0;
        if (type == "Solid") depth = 1;
        if (type == "MultiSolid" || type == "CompositeSolid") depth = 2;
        if (depth < 0) return;  // points, lines, templates: no facade
        const auto b = g.find("boundaries");
        if (b == g.end()) {
            ++bad_rings;
            return;
        }
        const json *values = nullptr, *surfaces = nullptr;
        const auto sem = g.find("semantics");
        if (sem != g.end() && sem->is_object()) {
            const auto v = sem->find("values"), su = sem->find("surfaces");
            if (v != sem->end()) values = &*v;
            if (su != sem->end() && su->is_array()) surfaces = &*su;
        }
        nested(*b, values, surfaces, depth, s);
    }
};

}  // namespace

namespace {

struct Transform {
    double scale[3] = {1, 1, 1}, translate[3] = {0, 0, 0};
};

// The transform of 1.1 and 2.0 (optional in 1.0) of a CityJSON document; throws Error.
Transform transform_of(const json &doc, const std::string &path) {
    Transform t;
    try {
        if (doc.contains("transform")) {
            const json &tr = doc["transform"];
            for (int k = 0; k < 3; ++k)
                t.scale[k] = tr.at("scale").at(k).get<double>(),
                t.translate[k] = tr.at("translate").at(k).get<double>();
        }
    } catch (const json::exception &) {
        throw Error("CityJSON file '" + path + "': unreadable \"transform\"");
    }
    return t;
}

// The "vertices" of a document or a feature, through the transform; false when absent.
bool vertices_of(const json &doc, const Transform &t, Vertices &vertices, Model3dRead &out) {
    const auto vs = doc.find("vertices");
    if (vs == doc.end() || !vs->is_array()) return false;
    vertices.points.clear();
    vertices.points.reserve(vs->size());
    long bad_vertices = 0;
    for (const json &v : *vs) {
        Model3dPoint p{NAN, NAN, NAN};
        if (v.is_array() && v.size() >= 3 && v[0].is_number() && v[1].is_number() && v[2].is_number())
            p = {v[0].get<double>() * t.scale[0] + t.translate[0],
                 v[1].get<double>() * t.scale[1] + t.translate[1],
                 v[2].get<double>() * t.scale[2] + t.translate[2]};
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) ++bad_vertices;
        vertices.points.push_back(p);
    }
    if (bad_vertices > 0) out.warnings["cityjson: vertex not three finite numbers"] += bad_vertices;
    return true;
}

// Every Building and BuildingPart of a "CityObjects" object, in the object's order.
void read_objects(const json &objects, GeometryReader &reader, Model3dRead &out) {
    for (auto it = objects.begin(); it != objects.end(); ++it) {
        const json &o = it.value();
        if (!o.is_object()) continue;
        const std::string type = o.value("type", "");
        if (type != "Building" && type != "BuildingPart") continue;
        const auto geoms = o.find("geometry");
        if (geoms == o.end() || !geoms->is_array() || geoms->empty()) continue;  // a parent of parts
        // The highest level of detail up to 2.x: LoD3 facades add nothing a street trench
        // uses and cost more; several LoDs of one object are alternatives, not parts.
        const json *best = nullptr;
        double best_lod = -1.0;
        for (const json &g : *geoms) {
            const double lod = lod_of(g);
            if (!(lod < 3.0) || !(lod >= 1.0)) continue;
            if (lod > best_lod) best = &g, best_lod = lod;
        }
        if (!best) continue;  // LoD0 or LoD3 only
        double measured = -1.0;
        if (o.contains("attributes") && o["attributes"].is_object()) {
            const auto mh = o["attributes"].find("measuredHeight");
            if (mh != o["attributes"].end() && mh->is_number() && mh->get<double>() > 0.0)
                measured = mh->get<double>();
        }
        Model3dSurfaces s;
        try {
            reader.geometry(*best, s);
        } catch (const json::exception &) {
            ++out.warnings["cityjson: malformed geometry (object skipped)"];
            continue;
        }
        // A ring with a bad vertex is dropped by the bad-vertex NaN check below.
        for (auto *group : {&s.ground, &s.roof, &s.wall, &s.solid}) {
            const auto bad = std::remove_if(group->begin(), group->end(), [](const Model3dRing &r) {
                for (const Model3dPoint &p : r)
                    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) return true;
                return false;
            });
            reader.bad_rings += static_cast<long>(group->end() - bad);
            group->erase(bad, group->end());
        }
        add_model3d_building(it.key(), type == "BuildingPart", measured, s, &out);
    }
}

}  // namespace

Model3dRead read_cityjson(const std::string &path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error("cannot open CityJSON file '" + path + "'");
    // CityJSON Text Sequences (CityJSONSeq, .jsonl): a first line that is a whole CityJSON
    // object (the transform, the CRS, usually no objects), then one CityJSONFeature per line
    // with its own vertices, read one at a time. Anything else is one document.
    std::string first_line;
    std::getline(in, first_line);
    json doc = json::parse(first_line, nullptr, /*allow_exceptions=*/false);
    std::string().swap(first_line);  // a minified document is all on its first line
    const bool whole_first_line = !doc.is_discarded();
    const bool sequence = whole_first_line && doc.is_object() && doc.value("type", "") == "CityJSON" &&
                          in.peek() != std::ifstream::traits_type::eof();
    if (!whole_first_line) {  // a document over several lines
        in.clear();
        in.seekg(0);
        doc = json::parse(in, nullptr, /*allow_exceptions=*/false);
    }
    if (doc.is_discarded()) throw Error("CityJSON file '" + path + "' is not JSON (damaged or cut short?)");
    if (!doc.is_object() || doc.value("type", "") != "CityJSON")
        throw Error("'" + path + "' is JSON but not CityJSON (no \"type\": \"CityJSON\")");
    Model3dRead out;
    const std::string version =
        doc.contains("version") && doc["version"].is_string() ? doc["version"].get<std::string>() : "";
    if (version.empty() || (version[0] != '1' && version[0] != '2'))
        ++out.warnings["cityjson: version '" + version + "' not 1.x or 2.x, read as 2.0"];
    const Transform transform = transform_of(doc, path);
    Vertices vertices;
    if (!vertices_of(doc, transform, vertices, out) && !sequence)
        throw Error("CityJSON file '" + path + "' has no \"vertices\" array");
    if (doc.contains("metadata") && doc["metadata"].is_object()) {
        const json &m = doc["metadata"];
        const auto rs = m.find("referenceSystem");
        if (rs != m.end() && rs->is_string()) out.srs_name = srs_of(rs->get<std::string>());
    }
    const auto objects = doc.find("CityObjects");
    if ((objects == doc.end() || !objects->is_object()) && !sequence)
        throw Error("CityJSON file '" + path + "' has no \"CityObjects\"");
    GeometryReader reader{vertices};
    if (objects != doc.end() && objects->is_object()) read_objects(*objects, reader, out);
    if (sequence) {
        doc = json();  // the header's objects are done with
        std::string line;
        long bad_lines = 0;
        while (std::getline(in, line)) {
            if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
            const json feature = json::parse(line, nullptr, /*allow_exceptions=*/false);
            const auto fo = feature.is_object() ? feature.find("CityObjects") : feature.end();
            if (feature.is_discarded() || !feature.is_object() ||
                feature.value("type", "") != "CityJSONFeature" || fo == feature.end() || !fo->is_object() ||
                !vertices_of(feature, transform, vertices, out)) {
                ++bad_lines;  // a damaged or cut line loses its feature, not the file
                continue;
            }
            read_objects(*fo, reader, out);
        }
        if (in.bad()) throw Error("cannot read CityJSON file '" + path + "' (read error)");
        if (bad_lines > 0)
            out.warnings
                ["cityjson: sequence line not a CityJSONFeature with vertices and CityObjects (skipped)"] +=
                bad_lines;
    }
    if (reader.bad_rings > 0)
        out.warnings["cityjson: ring with a bad vertex index or too few vertices (skipped)"] +=
            reader.bad_rings;
    return out;
}

}  // namespace extract
}  // namespace ut
