#include "citygml.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <memory>
#include <sstream>
#include <utility>

#include <citygml/citygml.h>
#include <citygml/citygmllogger.h>
#include <citygml/citymodel.h>
#include <citygml/cityobject.h>
#include <citygml/geometry.h>
#include <citygml/linearring.h>
#include <citygml/polygon.h>
#include <libxml/xmlreader.h>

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

std::string xml_escaped(const char *text) {
    std::string out;
    for (const char *c = text; c && *c; ++c) {
        switch (*c) {
            case '&':
                out += "&amp;";
                break;
            case '<':
                out += "&lt;";
                break;
            case '>':
                out += "&gt;";
                break;
            case '"':
                out += "&quot;";
                break;
            default:
                out += *c;
        }
    }
    return out;
}

// The file's top-level members (cityObjectMember and any other child of the root but its
// own gml:boundedBy) in batches, each a CityModel document of its own: the root's start tag
// with every attribute (its namespace declarations), its gml:boundedBy, the batch's members.
// libxml2's streaming reader holds one member at a time, so memory is bounded by the batch,
// not the file. A member's xlinks must point into the member itself (as CityGML's own
// geometry references do); one member never sees another.
class MemberBatches {
  public:
    explicit MemberBatches(const std::string &path) : path_(path) {
        reader_ =
            xmlReaderForFile(path.c_str(), nullptr, XML_PARSE_NONET | XML_PARSE_HUGE | XML_PARSE_NOWARNING);
        if (!reader_) throw Error("cannot open CityGML file '" + path + "'");
        xmlTextReaderSetErrorHandler(reader_, &MemberBatches::on_error, this);
        // The root: its start tag, with its namespace declarations, heads every batch.
        while ((ret_ = xmlTextReaderRead(reader_)) == 1 &&
               xmlTextReaderNodeType(reader_) != XML_READER_TYPE_ELEMENT) {
        }
        check("no root element (not XML?)");
        if (ret_ != 1) throw Error("cannot read CityGML file '" + path + "': no root element (empty?)");
        const char *name = reinterpret_cast<const char *>(xmlTextReaderConstName(reader_));
        root_name_ = name ? name : "";
        head_ = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<" + root_name_;
        const bool empty = xmlTextReaderIsEmptyElement(reader_) == 1;
        while (xmlTextReaderMoveToNextAttribute(reader_) == 1)
            head_ += std::string(" ") + reinterpret_cast<const char *>(xmlTextReaderConstName(reader_)) +
                     "=\"" + xml_escaped(reinterpret_cast<const char *>(xmlTextReaderConstValue(reader_))) +
                     "\"";
        xmlTextReaderMoveToElement(reader_);
        head_ += ">";
        ret_ = empty ? 0 : xmlTextReaderRead(reader_);
        check("the XML is cut short");
    }
    ~MemberBatches() { xmlFreeTextReader(reader_); }
    MemberBatches(const MemberBatches &) = delete;
    MemberBatches &operator=(const MemberBatches &) = delete;

    // The next batch of up to max_members members (and at most about max_bytes of them) as
    // a document; false when every member has been given.
    bool next(size_t max_members, size_t max_bytes, std::string &doc) {
        std::string members;
        size_t count = 0;
        while (ret_ == 1 && count < max_members && members.size() < max_bytes) {
            if (xmlTextReaderNodeType(reader_) != XML_READER_TYPE_ELEMENT ||
                xmlTextReaderDepth(reader_) != 1) {
                ret_ = xmlTextReaderRead(reader_);
                continue;
            }
            xmlChar *outer = xmlTextReaderReadOuterXml(reader_);
            check("the XML is damaged");
            if (!outer) throw Error("CityGML file '" + path_ + "': cannot read a member" + where());
            const char *local = reinterpret_cast<const char *>(xmlTextReaderConstLocalName(reader_));
            if (local && std::string(local) == "boundedBy" && !seen_member_)
                bounded_by_ += reinterpret_cast<const char *>(outer);
            else
                members += reinterpret_cast<const char *>(outer), ++count, seen_member_ = true;
            xmlFree(outer);
            ret_ = xmlTextReaderNext(reader_);  // past the member's subtree
        }
        check("the XML is damaged or cut short");
        if (count == 0) return false;
        doc = head_ + bounded_by_ + members + "</" + root_name_ + ">\n";
        return true;
    }

  private:
    static void on_error(void *arg, const char *msg, xmlParserSeverities severity,
                         xmlTextReaderLocatorPtr loc) {
        auto *self = static_cast<MemberBatches *>(arg);
        if (severity != XML_PARSER_SEVERITY_ERROR && severity != XML_PARSER_SEVERITY_VALIDITY_ERROR) return;
        if (!self->error_.empty()) return;
        std::string m = msg ? msg : "XML error";
        while (!m.empty() && (m.back() == '\n' || m.back() == ' ')) m.pop_back();
        self->error_ = m + " at line " + std::to_string(xmlTextReaderLocatorLineNumber(loc));
    }
    std::string where() const { return error_.empty() ? std::string() : " (" + error_ + ")"; }
    void check(const char *what) {
        if (ret_ < 0 || !error_.empty())
            throw Error("cannot read CityGML file '" + path_ + "': " + what +
                        (error_.empty() ? std::string() : " (" + error_ + ")"));
    }

    std::string path_, root_name_, head_, bounded_by_, error_;
    xmlTextReaderPtr reader_ = nullptr;
    int ret_ = 0;
    bool seen_member_ = false;
};

std::shared_ptr<const citygml::CityModel> load_model(const std::string &what, std::istream *in,
                                                     const citygml::ParserParams &params,
                                                     const std::shared_ptr<CountingLogger> &logger) {
    std::shared_ptr<const citygml::CityModel> model;
    try {
        model = in ? citygml::load(*in, params, logger) : citygml::load(what, params, logger);
    } catch (const std::exception &e) {
        throw Error("cannot read CityGML file '" + what + "': " + e.what());
    } catch (...) {  // the XML parser's own exception types
        throw Error("cannot read CityGML file '" + what + "': the XML parser failed" +
                    (logger->first_error().empty() ? std::string() : " (" + logger->first_error() + ")"));
    }
    if (!model) {
        throw Error("cannot read CityGML file '" + what + "'" +
                    (logger->first_error().empty() ? std::string(": not CityGML, or damaged")
                                                   : ": " + logger->first_error()));
    }
    return model;
}

}  // namespace

Model3dRead read_citygml(const std::string &path, size_t batch_objects) {
    Model3dRead out;
    citygml::ParserParams params;
    params.objectsMask = COT::COT_Building | COT::COT_BuildingPart | COT::COT_WallSurface |
                         COT::COT_RoofSurface | COT::COT_GroundSurface | COT::COT_ClosureSurface;
    params.minLOD = 1;
    params.maxLOD = 2;
    params.tesselate = false;  // the rings as written, not triangles
    params.keepVertices = true;
    auto logger = std::make_shared<CountingLogger>(out.warnings);
    Walker w{out};
    bool first = true;
    auto walk = [&](const citygml::CityModel &model) {
        // The CRS: of the model, else of the objects' envelopes (which Berlin's tiles carry);
        // two different ones in one file are refused rather than mixed. Every batch has the
        // file's root and its envelope: the model's CRS is the file's.
        if (first) {
            out.srs_name = model.getSRSName();
            if (out.srs_name.empty()) out.srs_name = model.getEnvelope().srsName();
            first = false;
        }
        for (const citygml::CityObject *o : model.getRootCityObjects()) {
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
    };
    if (batch_objects == 0) {
        walk(*load_model(path, nullptr, params, logger));
    } else {
        MemberBatches batches(path);
        std::string doc;
        while (batches.next(batch_objects, kCityGmlBatchBytes, doc)) {
            std::istringstream in(doc);
            std::string().swap(doc);
            walk(*load_model(path, &in, params, logger));
        }
        if (first) walk(*load_model(path, nullptr, params, logger));  // no member: what the file is
    }
    if (w.bad_rings > 0)
        out.warnings["citygml: polygon with a non-finite or short ring (skipped)"] += w.bad_rings;
    return out;
}

}  // namespace extract
}  // namespace ut
