// The UTB map blob (docs/map-blob.md) inside the SDK: its header as read by ut_map_from_blob
// (map_blob.cpp, firmware core too), and the writer (map_blob_write.cpp, host only: it reads
// GeoPackages and allocates).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "urbantrench/ut.h"

namespace ut::map {

// A blob's header, as read and checked by read_blob_header().
struct BlobHeader {
    uint16_t format_major = 0, format_minor = 0;
    uint32_t header_size = 0;
    uint64_t total_size = 0;
    uint32_t crc32 = 0;
    uint32_t flags = 0;
    uint64_t num_arcs = 0, num_vertices = 0, num_openings = 0;
    uint64_t arcs_offset = 0, vertices_offset = 0, openings_offset = 0;
    uint32_t arc_record_size = 0, vertex_record_size = 0, opening_record_size = 0;
    uint16_t layout_major = 0, layout_minor = 0;
    unsigned char source_sha256[32] = {};
};

// The header's checks of ut_map_from_blob in their order, up to and including the sections'
// bounds (not UT_ERR_MAP_EMPTY, nor the arcs' own checks). Allocates nothing.
ut_status read_blob_header(const void *blob, size_t size_bytes, BlobHeader *out);

// One opening for the writer: the arc it belongs to by arc_id, as in ut_openings.
struct BlobOpening {
    int64_t arc_id = 0;
    int32_t side = 0;  // +1 left, -1 right
    double start_m = 0, end_m = 0;
};

// What a blob carries besides its arcs.
struct BlobMeta {
    int layout_major = 0, layout_minor = 0;  // 0, 0: the SDK's own layout
    unsigned char source_sha256[32] = {};     // zeros: no source file
};

// Writes a blob of these arcs (any order: written in arc_id order, each arc's vertices as
// given, repeats included, so the reader drops what ut_map_from_arcs drops) and openings
// (any order: written in the map's). The result is checked with ut_map_from_blob_memory_size
// before it is returned: a blob the SDK would refuse is never written. UT_OK, or that check's
// status (UT_ERR_MAP_CORRUPT also for an opening of an arc_id not among the arcs, two arcs
// with one arc_id), UT_ERR_NULL_ARGUMENT (an arc without vertices), UT_ERR_OUT_OF_MEMORY.
ut_status write_blob(const ut_arc *arcs, size_t num_arcs, const BlobOpening *openings, size_t num_openings,
                     const BlobMeta &meta, std::vector<unsigned char> *blob);

// The blob of a trench map GeoPackage, read by ut_map_open's reader (every check of
// ut_map_open; its arcs, openings and layout version carried over), with source_sha256 the
// 32 bytes given (the file's SHA-256, which the extractor's tools compute; NULL: zeros).
// The statuses of ut_map_open, then write_blob's.
ut_status blob_from_geopackage(const char *path, const unsigned char *source_sha256,
                               std::vector<unsigned char> *blob);

}  // namespace ut::map
