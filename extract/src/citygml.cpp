#include "citygml.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <memory>
#include <utility>

#include <citygml/citygml.h>
#include <citygml/citygmllogger.h>
#include <citygml/citymodel.h>
#include <citygml/cityobject.h>
#include <citygml/geometry.h>
#include <citygml/linearring.h>
#include <citygml/polygon.h>

#include "urbantrench/extract/layers.hpp"

namespace ut {
namespace extract {

namespace {

using COT = citygml::CityObject::CityObjectsType;

// libcitygml's messages become counted warnings instead of lines on stderr. Its base has
// no virtual destructor; this final class is only ever owned as itself (make_shared).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wnon-virtual-dtor"
class CountingLogger final : public citygml::CityGMLLogger {
  public:
    explicit CountingLogger(std::map<std::string, long> &counts)
        : citygml::CityGMLLogger(LOGLEVEL::LL_WARNING), counts_(counts) {}
    void log(LOGLEVEL level, const std::string &message, const char *, int) const override {
        // Without the position ("... at line 6295, column 3"), so that one kind counts once.
        std::string m = message.substr(0, std::min(message.find('\n'), message.find(" at ")));
        if (m.size() > 80) m.resize(80);
        ++counts_[std::string("citygml ") + (level == LOGLEVEL::LL_ERROR ? "error" : "warning") + ": " + m];
        if (level == LOGLEVEL::LL_ERROR && first_error_.empty()) first_error_ = message;
    }
    const std::string &first_error() const { return first_error_; }

  private:
    std::map<std::string, long> &counts_;
    mutable std::string first_error_;
};
#pragma GCC diagnostic pop

bool finite_ring(const std::vector<TVec3d> &v) {
    if (v.size() < 3) return false;
    for (const TVec3d &p : v)
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) return false;
    return true;
}

void collect(const citygml::Geometry &g, std::vector<Model3dRing> &out, long &bad) {
    for (unsigned i = 0; i < g.getPolygonsCount(); ++i) {
        const auto poly = g.getPolygon(i);
        if (!poly || !poly->exteriorRing()) continue;
        const std::vector<TVec3d> &v = poly->exteriorRing()->getVertices();
        if (!finite_ring(v)) {
            ++bad;
            continue;
        }
        Model3dRing r;
        for (const TVec3d &p : v) r.push_back({p.x, p.y, p.z});
        out.push_back(std::move(r));
    }
    for (unsigned i = 0; i < g.getGeometriesCount(); ++i) collect(g.getGeometry(i), out, bad);
}

void collect_object(const citygml::CityObject &o, std::vector<Model3dRing> &out, long &bad) {
    for (unsigned i = 0; i < o.getGeometriesCount(); ++i) collect(o.getGeometry(i), out, bad);
}

struct Walker {
    Model3dRead &out;
    long bad_rings = 0;

    // A Building or BuildingPart: its own surfaces, its parts as buildings of their own.
    void building(const citygml::CityObject &o, bool is_part) {
        Model3dSurfaces s;
        collect_object(o, s.solid, bad_rings);
        for (unsigned i = 0; i < o.getChildCityObjectsCount(); ++i) {
            const citygml::CityObject &c = o.getChildCityObject(i);
            switch (c.getType()) {
                case COT::COT_BuildingPart:
                    building(c, true);
                    break;
                case COT::COT_GroundSurface:
                    collect_object(c, s.ground, bad_rings);
                    break;
                case COT::COT_RoofSurface:
                    collect_object(c, s.roof, bad_rings);
                    break;
                case COT::COT_WallSurface:
                case COT::COT_ClosureSurface:
                    collect_object(c, s.wall, bad_rings);
                    break;
                default:
                    break;  // installations, doors, windows: no facade of their own
            }
        }
        finish(o, is_part, s);
    }

    void finish(const citygml::CityObject &o, bool is_part, const Model3dSurfaces &s) {
        // libcitygml keys attributes by the lower-cased qualified name.
        std::string mh = o.getAttribute("bldg:measuredheight");
        if (mh.empty()) mh = o.getAttribute("measuredheight");
        double measured = -1.0;
        if (!mh.empty()) {
            char *end = nullptr;
            const double v = std::strtod(mh.c_str(), &end);
            if (end != mh.c_str() && std::isfinite(v) && v > 0.0) measured = v;
        }
        add_model3d_building(o.getId(), is_part, measured, s, &out);
    }
};

}  // namespace

Model3dRead read_citygml(const std::string &path) {
    Model3dRead out;
    citygml::ParserParams params;
    params.objectsMask = COT::COT_Building | COT::COT_BuildingPart | COT::COT_WallSurface |
                         COT::COT_RoofSurface | COT::COT_GroundSurface | COT::COT_ClosureSurface;
    params.minLOD = 1;
    params.maxLOD = 2;
    params.tesselate = false;  // the rings as written, not triangles
    params.keepVertices = true;
    auto logger = std::make_shared<CountingLogger>(out.warnings);
    std::shared_ptr<const citygml::CityModel> model;
    try {
        model = citygml::load(path, params, logger);
    } catch (const std::exception &e) {
        throw Error("cannot read CityGML file '" + path + "': " + e.what());
    } catch (...) {  // the XML parser's own exception types
        throw Error("cannot read CityGML file '" + path + "': the XML parser failed" +
                    (logger->first_error().empty() ? std::string() : " (" + logger->first_error() + ")"));
    }
    if (!model) {
        throw Error("cannot read CityGML file '" + path + "'" +
                    (logger->first_error().empty() ? std::string(": not CityGML, or damaged")
                                                   : ": " + logger->first_error()));
    }
    // The CRS: of the model, else of the objects' envelopes (which Berlin's tiles carry);
    // two different ones in one file are refused rather than mixed.
    out.srs_name = model->getSRSName();
    if (out.srs_name.empty()) out.srs_name = model->getEnvelope().srsName();
    Walker w{out};
    for (const citygml::CityObject *o : model->getRootCityObjects()) {
        if (!o) continue;
        const std::string &own = o->getEnvelope().srsName();
        if (!own.empty()) {
            if (out.srs_name.empty())
                out.srs_name = own;
            else if (own != out.srs_name)
                throw Error("CityGML file '" + path + "' mixes coordinate reference systems (" +
                            out.srs_name + ", " + own + ")");
        }
        if (o->getType() == COT::COT_Building) w.building(*o, false);
        if (o->getType() == COT::COT_BuildingPart) w.building(*o, true);
    }
    if (w.bad_rings > 0)
        out.warnings["citygml: polygon with a non-finite or short ring (skipped)"] += w.bad_rings;
    return out;
}

}  // namespace extract
}  // namespace ut
