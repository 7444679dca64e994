// ut_map_from_blob and its caller-memory forms: a UTB blob (docs/map-blob.md) read as a source
// of map_build.hpp, the build ut_map_from_arcs uses, so the map is the same as the arcs' (and
// the GeoPackage's they came from). Part of the firmware core: no SQLite, no allocation but
// ut_map_from_blob's one block, every field read byte by byte (no casted pointer into the blob).
// Exceptions stop here.
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "map/map_blob.hpp"
#include "map/map_blob_format.hpp"
#include "map/map_build.hpp"
#include "map/map_data.hpp"
#include "map/trench_map_schema.h"
#include "urbantrench/ut.h"

namespace ut::map {

namespace {

namespace b = blob;

// [offset, offset + count * record) inside [header_size, total), without overflow.
bool section_fits(uint64_t offset, uint64_t count, uint32_t record, uint64_t header_size, uint64_t total,
                  uint64_t *end) {
    if (offset % b::kSectionAlign != 0 || offset < header_size || offset > total) return false;
    if (count > (total - offset) / record) return false;
    *end = offset + count * record;
    return true;
}

}  // namespace

ut_status read_blob_header(const void *blob_bytes, size_t size_bytes, BlobHeader *out) {
    const unsigned char *p = static_cast<const unsigned char *>(blob_bytes);
    const size_t magic = size_bytes < sizeof b::kMagic ? size_bytes : sizeof b::kMagic;
    if (std::memcmp(p, b::kMagic, magic) != 0) return UT_ERR_MAP_NOT_BLOB;
    if (size_bytes < b::header::kHeaderSizeAt) return UT_ERR_MAP_TRUNCATED;
    BlobHeader h;
    h.format_major = b::load_u16(p + b::header::kFormatMajorAt);
    h.format_minor = b::load_u16(p + b::header::kFormatMinorAt);
    if (h.format_major != b::kFormatMajor) return UT_ERR_MAP_VERSION;
    if (size_bytes < b::kHeaderSize) return UT_ERR_MAP_TRUNCATED;
    h.header_size = b::load_u32(p + b::header::kHeaderSizeAt);
    h.total_size = b::load_u64(p + b::header::kTotalSizeAt);
    if (h.header_size < b::kHeaderSize || h.header_size % b::kSectionAlign != 0 || h.total_size < h.header_size)
        return UT_ERR_MAP_CORRUPT;
    if (size_bytes < h.total_size) return UT_ERR_MAP_TRUNCATED;
    // From here on every byte of [0, total_size) may be read: total_size <= size_bytes.
    const size_t total = static_cast<size_t>(h.total_size);
    h.crc32 = b::load_u32(p + b::header::kCrcAt);
    if (b::blob_crc32(p, total) != h.crc32) return UT_ERR_MAP_CHECKSUM;
    h.layout_major = b::load_u16(p + b::header::kLayoutMajorAt);
    h.layout_minor = b::load_u16(p + b::header::kLayoutMinorAt);
    if (h.layout_major != map_schema::kLayoutMajor) return UT_ERR_MAP_VERSION;
    h.flags = b::load_u32(p + b::header::kFlagsAt);
    h.num_arcs = b::load_u64(p + b::header::kNumArcsAt);
    h.num_vertices = b::load_u64(p + b::header::kNumVerticesAt);
    h.num_openings = b::load_u64(p + b::header::kNumOpeningsAt);
    h.arcs_offset = b::load_u64(p + b::header::kArcsOffsetAt);
    h.vertices_offset = b::load_u64(p + b::header::kVerticesOffsetAt);
    h.openings_offset = b::load_u64(p + b::header::kOpeningsOffsetAt);
    h.arc_record_size = b::load_u32(p + b::header::kArcRecordSizeAt);
    h.vertex_record_size = b::load_u32(p + b::header::kVertexRecordSizeAt);
    h.opening_record_size = b::load_u32(p + b::header::kOpeningRecordSizeAt);
    std::memcpy(h.source_sha256, p + b::header::kSourceSha256At, sizeof h.source_sha256);
    const uint32_t records[3] = {h.arc_record_size, h.vertex_record_size, h.opening_record_size};
    const uint32_t minimum[3] = {b::kArcRecordSize, b::kVertexRecordSize, b::kOpeningRecordSize};
    for (int k = 0; k < 3; ++k)
        if (records[k] < minimum[k] || records[k] % b::kSectionAlign != 0) return UT_ERR_MAP_CORRUPT;
    // Each section inside the blob after the header, and no two of them overlapping (an empty
    // section overlaps nothing).
    const uint64_t offsets[3] = {h.arcs_offset, h.vertices_offset, h.openings_offset};
    const uint64_t counts[3] = {h.num_arcs, h.num_vertices, h.num_openings};
    uint64_t ends[3] = {0, 0, 0};
    for (int k = 0; k < 3; ++k)
        if (!section_fits(offsets[k], counts[k], records[k], h.header_size, h.total_size, &ends[k]))
            return UT_ERR_MAP_CORRUPT;
    for (int i = 0; i < 3; ++i)
        for (int j = i + 1; j < 3; ++j)
            if (ends[i] > offsets[i] && ends[j] > offsets[j] && offsets[i] < ends[j] && offsets[j] < ends[i])
                return UT_ERR_MAP_CORRUPT;
    *out = h;
    return UT_OK;
}

namespace {

// A blob's vertices as a source of map_build.hpp's points.
struct BlobPoints {
    const unsigned char *first;  // the arc's first vertex record
    size_t stride;
    double lon(size_t k) const { return b::load_f64(first + k * stride); }
    double lat(size_t k) const { return b::load_f64(first + k * stride + 8); }
};

// A checked blob (read_blob_header) as a source of map_build.hpp. Every record read here lies
// inside the sections the header checked; check(i) checks what makes arc i's vertex range
// lie inside its section.
class BlobSource {
  public:
    BlobSource(const unsigned char *p, const BlobHeader &h) : p_(p), h_(h) {}
    size_t num_arcs() const { return static_cast<size_t>(h_.num_arcs); }
    ut_status check(size_t i) const {
        const unsigned char *r = arc_record(i);
        const uint64_t first = b::load_u64(r + b::arc::kFirstVertexAt);
        const uint64_t n = b::load_u32(r + b::arc::kNumVerticesAt);
        // The arcs' vertex ranges follow each other from 0 to num_vertices, in arc order.
        uint64_t expected = 0;
        if (i > 0) {
            const unsigned char *q = arc_record(i - 1);
            if (b::load_i64(q + b::arc::kArcIdAt) >= b::load_i64(r + b::arc::kArcIdAt)) return UT_ERR_MAP_CORRUPT;
            expected = b::load_u64(q + b::arc::kFirstVertexAt) + b::load_u32(q + b::arc::kNumVerticesAt);
        }
        if (first != expected || n > h_.num_vertices - first) return UT_ERR_MAP_CORRUPT;
        if (i + 1 == num_arcs() && first + n != h_.num_vertices) return UT_ERR_MAP_CORRUPT;
        return UT_OK;
    }
    Arc attributes(size_t i) const {
        const unsigned char *r = arc_record(i);
        Arc a{};
        a.arc_id = b::load_i64(r + b::arc::kArcIdAt);
        a.source_id = b::load_i64(r + b::arc::kSourceIdAt);
        double v[10];
        for (int k = 0; k < 10; ++k) v[k] = b::load_f64(r + b::arc::kWLeftAt + 8 * k);
        a.trench = {v[0], v[1], v[2], v[3]};
        a.coverage_left = v[4];
        a.coverage_right = v[5];
        a.w_left_spread_m = v[6];
        a.w_right_spread_m = v[7];
        a.h_left_spread_m = v[8];
        a.h_right_spread_m = v[9];
        return a;
    }
    uint32_t num_points(size_t i) const { return b::load_u32(arc_record(i) + b::arc::kNumVerticesAt); }
    BlobPoints points(size_t i) const {
        const uint64_t first = b::load_u64(arc_record(i) + b::arc::kFirstVertexAt);
        return BlobPoints{p_ + static_cast<size_t>(h_.vertices_offset) + static_cast<size_t>(first) * h_.vertex_record_size,
                          h_.vertex_record_size};
    }
    size_t num_openings() const { return static_cast<size_t>(h_.num_openings); }
    Opening opening(size_t k) const {
        const unsigned char *r = p_ + static_cast<size_t>(h_.openings_offset) + k * h_.opening_record_size;
        Opening o{};
        o.arc = b::load_u32(r);
        o.side = b::load_i32(r + 4);
        o.start_m = b::load_f64(r + 8);
        o.end_m = b::load_f64(r + 16);
        return o;
    }
    void layout(int *major, int *minor) const {
        *major = h_.layout_major;
        *minor = h_.layout_minor;
    }

  private:
    const unsigned char *arc_record(size_t i) const {
        return p_ + static_cast<size_t>(h_.arcs_offset) + i * h_.arc_record_size;
    }
    const unsigned char *p_;
    BlobHeader h_;
};

// read_blob_header() and the source over it: every check of the header, then the source's.
ut_status open_source(const void *blob, size_t size_bytes, BlobHeader *h) {
    if (blob == nullptr) return UT_ERR_NULL_ARGUMENT;
    return read_blob_header(blob, size_bytes, h);
}

}  // namespace

}  // namespace ut::map

extern "C" {

ut_status ut_map_from_blob_memory_size(const void *blob, size_t size_bytes, size_t *bytes) {
    if (bytes == nullptr) return UT_ERR_NULL_ARGUMENT;
    *bytes = 0;
    ut::map::BlobHeader h;
    const ut_status s = ut::map::open_source(blob, size_bytes, &h);
    if (s != UT_OK) return s;
    return ut::map::memory_size_of(ut::map::BlobSource(static_cast<const unsigned char *>(blob), h), bytes);
}

ut_status ut_map_from_blob_in(const void *blob, size_t size_bytes, void *memory, size_t memory_bytes, ut_map **map) {
    if (map == nullptr) return UT_ERR_NULL_ARGUMENT;
    *map = nullptr;
    if (memory == nullptr) return UT_ERR_NULL_ARGUMENT;
    ut::map::BlobHeader h;
    const ut_status s = ut::map::open_source(blob, size_bytes, &h);
    if (s != UT_OK) return s;
    return ut::map::build_in_caller_memory(ut::map::BlobSource(static_cast<const unsigned char *>(blob), h), memory,
                                           memory_bytes, map);
}

ut_status ut_map_from_blob(const void *blob, size_t size_bytes, ut_map **map) {
    if (map == nullptr) return UT_ERR_NULL_ARGUMENT;
    *map = nullptr;
    ut::map::BlobHeader h;
    const ut_status s = ut::map::open_source(blob, size_bytes, &h);
    if (s != UT_OK) return s;
    return ut::map::build_in_heap_block(ut::map::BlobSource(static_cast<const unsigned char *>(blob), h), map);
}

}  // extern "C"
