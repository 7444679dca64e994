// Writing a UTB map blob (docs/map-blob.md): from arcs (write_blob) or from a trench map
// GeoPackage read by ut_map_open's own reader (blob_from_geopackage). Host only (it allocates
// and reads SQLite files): not part of the firmware core, which only reads blobs.
#include <algorithm>
#include <cstring>
#include <new>
#include <numeric>
#include <vector>

#include "map/map_blob.hpp"
#include "map/map_blob_format.hpp"
#include "map/map_data.hpp"
#include "map/trench_map_schema.h"
#include "urbantrench/ut.h"

namespace ut::map {

namespace {

namespace b = blob;

uint64_t align_up(uint64_t v) {
    return (v + b::kSectionAlign - 1) / b::kSectionAlign * b::kSectionAlign;
}

}  // namespace

ut_status write_blob(const ut_arc *arcs, size_t num_arcs, const BlobOpening *openings, size_t num_openings,
                     const BlobMeta &meta, std::vector<unsigned char> *out) {
    if (out == nullptr || (arcs == nullptr && num_arcs > 0) || (openings == nullptr && num_openings > 0))
        return UT_ERR_NULL_ARGUMENT;
    try {
        // Arcs in arc_id order (the blob requires it), each arc's vertices as given.
        std::vector<size_t> order(num_arcs);
        std::iota(order.begin(), order.end(), size_t{0});
        std::stable_sort(order.begin(), order.end(),
                         [arcs](size_t x, size_t y) { return arcs[x].arc_id < arcs[y].arc_id; });
        uint64_t num_vertices = 0;
        for (size_t i = 0; i < num_arcs; ++i) {
            if (arcs[i].lon_lat_deg == nullptr && arcs[i].num_vertices > 0) return UT_ERR_NULL_ARGUMENT;
            num_vertices += arcs[i].num_vertices;
        }
        for (size_t k = 1; k < num_arcs; ++k)
            if (arcs[order[k - 1]].arc_id == arcs[order[k]].arc_id) return UT_ERR_MAP_CORRUPT;
        // Openings by arc index, in the map's order (arc, left first, start, end).
        std::vector<Opening> ops(num_openings);
        for (size_t k = 0; k < num_openings; ++k) {
            const auto it = std::lower_bound(order.begin(), order.end(), openings[k].arc_id,
                                             [arcs](size_t i, int64_t id) { return arcs[i].arc_id < id; });
            if (it == order.end() || arcs[*it].arc_id != openings[k].arc_id) return UT_ERR_MAP_CORRUPT;
            ops[k].arc = static_cast<uint32_t>(it - order.begin());
            ops[k].side = openings[k].side;
            ops[k].start_m = openings[k].start_m;
            ops[k].end_m = openings[k].end_m;
        }
        std::stable_sort(ops.begin(), ops.end(), [](const Opening &x, const Opening &y) {
            if (x.arc != y.arc) return x.arc < y.arc;
            if (x.side != y.side) return x.side > y.side;
            if (x.start_m != y.start_m) return x.start_m < y.start_m;
            return x.end_m < y.end_m;
        });

        // Header, arcs, openings, vertices, each section 8-aligned (all records are multiples of 8).
        const uint64_t arcs_offset = b::kHeaderSize;
        const uint64_t openings_offset = align_up(arcs_offset + uint64_t{num_arcs} * b::kArcRecordSize);
        const uint64_t vertices_offset = align_up(openings_offset + uint64_t{num_openings} * b::kOpeningRecordSize);
        const uint64_t total = vertices_offset + num_vertices * b::kVertexRecordSize;
        if (total > SIZE_MAX) return UT_ERR_OUT_OF_MEMORY;
        std::vector<unsigned char> blob(static_cast<size_t>(total), 0);
        unsigned char *p = blob.data();
        namespace h = b::header;
        std::memcpy(p + h::kMagicAt, b::kMagic, sizeof b::kMagic);
        b::store_u16(p + h::kFormatMajorAt, b::kFormatMajor);
        b::store_u16(p + h::kFormatMinorAt, b::kFormatMinor);
        b::store_u32(p + h::kHeaderSizeAt, b::kHeaderSize);
        b::store_u64(p + h::kTotalSizeAt, total);
        b::store_u64(p + h::kNumArcsAt, num_arcs);
        b::store_u64(p + h::kNumVerticesAt, num_vertices);
        b::store_u64(p + h::kNumOpeningsAt, num_openings);
        b::store_u64(p + h::kArcsOffsetAt, arcs_offset);
        b::store_u64(p + h::kVerticesOffsetAt, vertices_offset);
        b::store_u64(p + h::kOpeningsOffsetAt, openings_offset);
        b::store_u32(p + h::kArcRecordSizeAt, b::kArcRecordSize);
        b::store_u32(p + h::kVertexRecordSizeAt, b::kVertexRecordSize);
        b::store_u32(p + h::kOpeningRecordSizeAt, b::kOpeningRecordSize);
        const bool sdk_layout = meta.layout_major == 0 && meta.layout_minor == 0;
        b::store_u16(p + h::kLayoutMajorAt,
                     static_cast<uint16_t>(sdk_layout ? map_schema::kLayoutMajor : meta.layout_major));
        b::store_u16(p + h::kLayoutMinorAt,
                     static_cast<uint16_t>(sdk_layout ? map_schema::kLayoutMinor : meta.layout_minor));
        std::memcpy(p + h::kSourceSha256At, meta.source_sha256, sizeof meta.source_sha256);

        uint64_t vertex = 0;
        for (size_t k = 0; k < num_arcs; ++k) {
            const ut_arc &a = arcs[order[k]];
            unsigned char *r = p + arcs_offset + k * b::kArcRecordSize;
            b::store_i64(r + b::arc::kArcIdAt, a.arc_id);
            b::store_i64(r + b::arc::kSourceIdAt, a.source_id);
            const double v[10] = {a.trench.w_left_m,  a.trench.w_right_m, a.trench.h_left_m,  a.trench.h_right_m,
                                  a.coverage_left,    a.coverage_right,    a.w_left_spread_m,  a.w_right_spread_m,
                                  a.h_left_spread_m,  a.h_right_spread_m};
            for (int f = 0; f < 10; ++f) b::store_f64(r + b::arc::kWLeftAt + 8 * f, v[f]);
            b::store_u64(r + b::arc::kFirstVertexAt, vertex);
            b::store_u32(r + b::arc::kNumVerticesAt, a.num_vertices);
            for (uint32_t i = 0; i < a.num_vertices; ++i, ++vertex) {
                unsigned char *q = p + vertices_offset + vertex * b::kVertexRecordSize;
                b::store_f64(q, a.lon_lat_deg[2 * i]);
                b::store_f64(q + 8, a.lon_lat_deg[2 * i + 1]);
            }
        }
        for (size_t k = 0; k < num_openings; ++k) {
            unsigned char *r = p + openings_offset + k * b::kOpeningRecordSize;
            b::store_u32(r, ops[k].arc);
            b::store_i32(r + 4, ops[k].side);
            b::store_f64(r + 8, ops[k].start_m);
            b::store_f64(r + 16, ops[k].end_m);
        }
        b::store_u32(p + h::kCrcAt, b::blob_crc32(p, blob.size()));

        // Never a blob the SDK would refuse.
        size_t bytes = 0;
        const ut_status s = ut_map_from_blob_memory_size(blob.data(), blob.size(), &bytes);
        if (s != UT_OK) return s;
        *out = std::move(blob);
        return UT_OK;
    } catch (const std::bad_alloc &) {
        return UT_ERR_OUT_OF_MEMORY;
    } catch (...) {
        return UT_ERR_INTERNAL;
    }
}

ut_status blob_from_geopackage(const char *path, const unsigned char *source_sha256,
                               std::vector<unsigned char> *out) {
    if (path == nullptr || out == nullptr) return UT_ERR_NULL_ARGUMENT;
    try {
        MapData data;
        SourceVertices source;
        const ut_status s = read_map_file(path, &data, nullptr, &source);
        if (s != UT_OK) return s;
        // The reader's arcs with their vertices as the file has them, so that the blob's
        // reader drops exactly the repeats ut_map_open dropped.
        std::vector<ut_arc> arcs(data.arcs.size());
        size_t at = 0;
        for (size_t i = 0; i < data.arcs.size(); ++i) {
            const Arc &a = data.arcs[i];
            ut_arc &u = arcs[i];
            u = ut_arc{};
            u.arc_id = a.arc_id;
            u.source_id = a.source_id;
            u.trench = a.trench;
            u.coverage_left = a.coverage_left;
            u.coverage_right = a.coverage_right;
            u.w_left_spread_m = a.w_left_spread_m;
            u.w_right_spread_m = a.w_right_spread_m;
            u.h_left_spread_m = a.h_left_spread_m;
            u.h_right_spread_m = a.h_right_spread_m;
            u.lon_lat_deg = &source.lon_lat_deg[2 * at];
            u.num_vertices = source.counts[i];
            at += source.counts[i];
        }
        std::vector<BlobOpening> openings(data.openings.size());
        for (size_t k = 0; k < data.openings.size(); ++k) {
            const Opening &o = data.openings[k];
            openings[k].arc_id = data.arcs[o.arc].arc_id;
            openings[k].side = o.side;
            openings[k].start_m = o.start_m;
            openings[k].end_m = o.end_m;
        }
        BlobMeta meta;
        meta.layout_major = data.info.layout_version_major;
        meta.layout_minor = data.info.layout_version_minor;
        if (source_sha256 != nullptr) std::memcpy(meta.source_sha256, source_sha256, sizeof meta.source_sha256);
        return write_blob(arcs.data(), arcs.size(), openings.data(), openings.size(), meta, out);
    } catch (const std::bad_alloc &) {
        return UT_ERR_OUT_OF_MEMORY;
    } catch (...) {
        return UT_ERR_INTERNAL;
    }
}

}  // namespace ut::map
