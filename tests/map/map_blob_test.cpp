// ut_map_from_blob and its arena forms, and the SDK's blob writer (map_blob_write.cpp):
//  - a blob made from a GeoPackage (arcs with a repeated vertex, openings, layout 1.2) answers
//    every query as ut_map_open on that GeoPackage, memcmp-equal, and ut_solve with it gives
//    the GeoPackage map's solutions bit for bit; a blob of ut_arcs answers as ut_map_from_arcs;
//  - the layout of docs/map-blob.md, read here at the offsets the document gives (not through
//    the SDK's constants), and its CRC-32 (the check value of the ISO-HDLC CRC);
//  - every malformed blob is its documented status: every truncation, every single-byte
//    change, and each field made wrong one at a time (with the CRC made right again, so that
//    the check behind it is the one reached), never a crash or a read outside the blob (this
//    program runs under ASan and UBSan in make test).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "map/map_blob.hpp"
#include "map/map_compare.hpp"
#include "map/map_test_util.hpp"
#include "urbantrench/ut.h"

namespace {

using ut_test::TestArc;
using Bytes = std::vector<unsigned char>;

constexpr double kLat = 60.1699, kLon = 24.9384;

// The document's offsets (docs/map-blob.md), written out here.
constexpr size_t kFormatMajorAt = 8, kHeaderSizeAt = 12, kTotalSizeAt = 16, kCrcAt = 24, kFlagsAt = 28;
constexpr size_t kNumArcsAt = 32, kNumVerticesAt = 40, kNumOpeningsAt = 48;
constexpr size_t kArcsOffsetAt = 56, kVerticesOffsetAt = 64, kOpeningsOffsetAt = 72;
constexpr size_t kArcRecordSizeAt = 80, kVertexRecordSizeAt = 84, kOpeningRecordSizeAt = 88;
constexpr size_t kLayoutMajorAt = 92, kLayoutMinorAt = 94;

uint64_t get(const Bytes &b, size_t at, int n) {
    uint64_t v = 0;
    for (int i = n - 1; i >= 0; --i) v = v << 8 | b[at + static_cast<size_t>(i)];
    return v;
}
void put(Bytes *b, size_t at, int n, uint64_t v) {
    for (int i = 0; i < n; ++i) (*b)[at + static_cast<size_t>(i)] = static_cast<unsigned char>(v >> (8 * i));
}
void put_f64(Bytes *b, size_t at, double v) {
    uint64_t u;
    std::memcpy(&u, &v, 8);
    put(b, at, 8, u);
}

// CRC-32/ISO-HDLC, bit by bit (not the SDK's table).
uint32_t crc32_bitwise(const unsigned char *p, size_t n, uint32_t crc = 0xFFFFFFFFu) {
    for (size_t i = 0; i < n; ++i) {
        crc ^= p[i];
        for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
    }
    return crc;
}
// The document's checksum: CRC-32 of [0, total) with the checksum field as zeros.
uint32_t blob_crc(const Bytes &b, size_t total) {
    Bytes copy(b.begin(), b.begin() + static_cast<std::ptrdiff_t>(total));
    put(&copy, kCrcAt, 4, 0);
    return crc32_bitwise(copy.data(), copy.size()) ^ 0xFFFFFFFFu;
}
// Makes the checksum right again after a change (over the total size the header now gives,
// clamped to the bytes there are).
void reseal(Bytes *b) {
    const size_t total = std::min<size_t>(b->size(), get(*b, kTotalSizeAt, 8));
    put(b, kCrcAt, 4, blob_crc(*b, total));
}

std::vector<TestArc> city() {
    std::vector<TestArc> arcs = ut_test::random_arcs(300, 21, kLat, kLon, 800.0);
    arcs[5].points.insert(arcs[5].points.begin() + 1, arcs[5].points[1]);  // dropped by every reader
    arcs[9].source_id = -42;
    std::reverse(arcs.begin(), arcs.end());
    return arcs;
}

// ut_openings rows for every fourth arc: one at the first node (left), one or two at the last.
std::vector<std::string> openings_rows(const std::vector<TestArc> &arcs) {
    std::vector<std::string> rows;
    auto row = [&](int64_t arc, const char *side, double start_m, double end_m) {
        rows.push_back("INSERT INTO ut_openings (arc_id, side, start_m, end_m, width_m, node, cross_arc_id) VALUES (" +
                       std::to_string(arc) + ", '" + side + "', " + std::to_string(start_m) + ", " +
                       std::to_string(end_m) + ", " + std::to_string(end_m - start_m) + ", 'last', 1)");
    };
    for (size_t i = 0; i < arcs.size(); i += 4) {
        const double len = 20.0 * static_cast<double>(arcs[i].points.size());
        row(arcs[i].arc_id, "left", -7.5, 6.25);
        row(arcs[i].arc_id, "right", len - 5.0, len + 9.0);
        if (i % 8 == 0) row(arcs[i].arc_id, "right", -9.0, 4.0);
    }
    return rows;
}

// A GeoPackage of the city at layout 1.2 with openings, and the blob the SDK makes of it.
struct CityMaps {
    std::vector<TestArc> arcs = city();
    std::string path;
    Bytes blob;
};
CityMaps city_maps(const ut_test::TempDir &dir) {
    CityMaps c;
    c.path = dir.file("city.gpkg");
    ut_test::MapOptions o;
    o.layout_minor = "2";
    o.extra_sql = openings_rows(c.arcs);
    EXPECT_EQ(ut_test::write_test_map(c.path, c.arcs, o), "");
    EXPECT_EQ(ut::map::blob_from_geopackage(c.path.c_str(), nullptr, &c.blob), UT_OK);
    return c;
}

TEST(MapBlob, FromAGeoPackageAnswersAndSolvesAsTheGeoPackage) {
    ut_test::TempDir dir;
    const CityMaps c = city_maps(dir);
    ut_map *file_map = nullptr, *blob_map = nullptr;
    ASSERT_EQ(ut_map_open(c.path.c_str(), &file_map), UT_OK);
    ASSERT_EQ(ut_map_from_blob(c.blob.data(), c.blob.size(), &blob_map), UT_OK);
    ut_map_info info;
    ASSERT_EQ(ut_map_info_get(blob_map, &info), UT_OK);
    EXPECT_EQ(info.num_arcs, 300);
    EXPECT_EQ(info.layout_version_minor, 2);  // the GeoPackage's, carried in the blob
    ut_test::expect_same_answers(file_map, blob_map, c.arcs, kLat, kLon, 1000.0, 75);
    ut_test::expect_same_solves(file_map, blob_map, c.arcs, 24);
    ut_map_region r;
    ASSERT_EQ(ut_map_region_get(blob_map, &r), UT_OK);
    EXPECT_EQ(r.whole_map, 1);
    size_t need = 0;
    ASSERT_EQ(ut_map_from_blob_memory_size(c.blob.data(), c.blob.size(), &need), UT_OK);
    EXPECT_EQ(r.memory_bytes, need);
    // The recentre of a whole map does nothing.
    EXPECT_EQ(ut_map_recentre(blob_map, kLat, kLon), UT_OK);
    ut_map_close(blob_map);
    ut_map_close(file_map);
}

// In caller memory, from a blob at any alignment (copied to odd addresses), into memory at
// any alignment: the same answers; exactly the size asked for, nothing written past it.
TEST(MapBlob, InCallerMemoryAtAnyAlignment) {
    ut_test::TempDir dir;
    const CityMaps c = city_maps(dir);
    ut_map *file_map = nullptr;
    ASSERT_EQ(ut_map_open(c.path.c_str(), &file_map), UT_OK);
    for (size_t misalign : {size_t{0}, size_t{1}, size_t{3}, size_t{8}, size_t{13}}) {
        Bytes shifted(c.blob.size() + 16);
        std::memcpy(shifted.data() + misalign, c.blob.data(), c.blob.size());
        const unsigned char *blob = shifted.data() + misalign;
        size_t need = 0;
        ASSERT_EQ(ut_map_from_blob_memory_size(blob, c.blob.size(), &need), UT_OK);
        std::vector<unsigned char> memory(need + 32, 0xEE);
        unsigned char *start = memory.data() + (misalign * 5) % 16;
        ut_map *m = nullptr;
        ASSERT_EQ(ut_map_from_blob_in(blob, c.blob.size(), start, need, &m), UT_OK) << misalign;
        for (unsigned char *q = start + need; q < memory.data() + memory.size(); ++q)
            ASSERT_EQ(*q, 0xEE) << "written past the size asked for";
        std::fill(shifted.begin(), shifted.end(), 0);  // the map holds its own copy
        if (misalign == 0) {
            ut_test::expect_same_answers(file_map, m, c.arcs, kLat, kLon, 1000.0, 75);
        } else {
            ut_match a, b;
            ASSERT_EQ(ut_map_match(file_map, kLat, kLon, NAN, 500.0, &a), UT_OK);
            ASSERT_EQ(ut_map_match(m, kLat, kLon, NAN, 500.0, &b), UT_OK);
            EXPECT_EQ(std::memcmp(&a, &b, sizeof a), 0);
        }
        ut_map_close(m);
    }
    ut_map_close(file_map);
}

// A blob of the caller's arcs answers as ut_map_from_arcs of the same arcs, and takes the
// same memory (no openings).
TEST(MapBlob, OfArcsAnswersAsFromArcs) {
    const std::vector<TestArc> arcs = city();
    std::vector<std::vector<double>> storage;
    const std::vector<ut_arc> u = ut_test::to_ut_arcs(arcs, &storage);
    Bytes blob;
    ASSERT_EQ(ut::map::write_blob(u.data(), u.size(), nullptr, 0, ut::map::BlobMeta{}, &blob), UT_OK);
    ut_map *from_arcs = nullptr, *from_blob = nullptr;
    ASSERT_EQ(ut_map_from_arcs(u.data(), u.size(), &from_arcs), UT_OK);
    ASSERT_EQ(ut_map_from_blob(blob.data(), blob.size(), &from_blob), UT_OK);
    ut_test::expect_same_answers(from_arcs, from_blob, arcs, kLat, kLon, 1000.0, 0);
    size_t arcs_bytes = 0, blob_bytes = 0;
    ASSERT_EQ(ut_map_from_arcs_memory_size(u.data(), u.size(), &arcs_bytes), UT_OK);
    ASSERT_EQ(ut_map_from_blob_memory_size(blob.data(), blob.size(), &blob_bytes), UT_OK);
    EXPECT_EQ(arcs_bytes, blob_bytes);
    ut_map_close(from_arcs);
    ut_map_close(from_blob);
    // The writer refuses what the reader would.
    std::vector<ut_arc> bad = u;
    bad[3].arc_id = bad[4].arc_id;
    EXPECT_EQ(ut::map::write_blob(bad.data(), bad.size(), nullptr, 0, ut::map::BlobMeta{}, &blob), UT_ERR_MAP_CORRUPT);
    bad = u;
    bad[3].trench.h_left_m = NAN;
    EXPECT_EQ(ut::map::write_blob(bad.data(), bad.size(), nullptr, 0, ut::map::BlobMeta{}, &blob), UT_ERR_MAP_CORRUPT);
    ut::map::BlobOpening stray;
    stray.arc_id = 123456789;
    stray.side = 1;
    stray.end_m = 5.0;
    EXPECT_EQ(ut::map::write_blob(u.data(), u.size(), &stray, 1, ut::map::BlobMeta{}, &blob), UT_ERR_MAP_CORRUPT);
    EXPECT_EQ(ut::map::blob_from_geopackage("/nonexistent/map.gpkg", nullptr, &blob), UT_ERR_MAP_NOT_FOUND);
}

// A small blob: three arcs (one with a repeated vertex), three openings.
Bytes small_blob() {
    std::vector<TestArc> arcs(3);
    for (int i = 0; i < 3; ++i) {
        arcs[i].arc_id = 10 + 5 * i;
        arcs[i].source_id = 700 + i;
        for (int k = 0; k < 3 + i; ++k)
            arcs[i].points.push_back({kLon + 0.0004 * k, kLat + 0.0003 * i + 0.0001 * (k % 2)});
    }
    arcs[1].points.insert(arcs[1].points.begin() + 2, arcs[1].points[2]);
    std::vector<std::vector<double>> storage;
    const std::vector<ut_arc> u = ut_test::to_ut_arcs(arcs, &storage);
    std::vector<ut::map::BlobOpening> o(3);
    o[0].arc_id = 15, o[0].side = -1, o[0].start_m = 30.0, o[0].end_m = 42.0;
    o[1].arc_id = 10, o[1].side = 1, o[1].start_m = -6.0, o[1].end_m = 7.0;
    o[2].arc_id = 15, o[2].side = 1, o[2].start_m = 50.0, o[2].end_m = 61.0;
    ut::map::BlobMeta meta;
    for (int i = 0; i < 32; ++i) meta.source_sha256[i] = static_cast<unsigned char>(i * 7 + 1);
    Bytes blob;
    EXPECT_EQ(ut::map::write_blob(u.data(), u.size(), o.data(), o.size(), meta, &blob), UT_OK);
    return blob;
}

ut_status from_blob(const Bytes &b, size_t size) {
    static int not_a_map;
    ut_map *m = reinterpret_cast<ut_map *>(&not_a_map);  // must be reset to NULL on failure
    const ut_status s = ut_map_from_blob(b.data(), size, &m);
    if (s != UT_OK) {
        EXPECT_EQ(m, nullptr);
    }
    ut_map_close(s == UT_OK ? m : nullptr);
    // The arena forms say the same.
    size_t need = 12345;
    const ut_status q = ut_map_from_blob_memory_size(b.data(), size, &need);
    EXPECT_EQ(q, s);
    if (q != UT_OK) {
        EXPECT_EQ(need, 0u);
    }
    static unsigned char memory[64 * 1024];
    ut_map *mi = nullptr;
    const ut_status i = ut_map_from_blob_in(b.data(), size, memory, sizeof memory, &mi);
    EXPECT_EQ(i, s);
    ut_map_close(mi);
    return s;
}
ut_status from_blob(const Bytes &b) {
    return from_blob(b, b.size());
}

TEST(MapBlob, TheDocumentsLayout) {
    const Bytes b = small_blob();
    ASSERT_GE(b.size(), 128u);
    const unsigned char magic[8] = {0x89, 'U', 'T', 'B', '\r', '\n', 0x1A, '\n'};
    EXPECT_EQ(std::memcmp(b.data(), magic, 8), 0);
    EXPECT_EQ(get(b, kFormatMajorAt, 2), 1u);
    EXPECT_EQ(get(b, kFormatMajorAt + 2, 2), 0u);
    EXPECT_EQ(get(b, kHeaderSizeAt, 4), 128u);
    EXPECT_EQ(get(b, kTotalSizeAt, 8), b.size());
    EXPECT_EQ(get(b, kCrcAt, 4), blob_crc(b, b.size()));
    EXPECT_EQ(get(b, kFlagsAt, 4), 0u);
    EXPECT_EQ(get(b, kNumArcsAt, 8), 3u);
    EXPECT_EQ(get(b, kNumVerticesAt, 8), 3u + 5u + 5u);  // the repeat is kept in the blob
    EXPECT_EQ(get(b, kNumOpeningsAt, 8), 3u);
    EXPECT_EQ(get(b, kArcRecordSizeAt, 4), 112u);
    EXPECT_EQ(get(b, kVertexRecordSizeAt, 4), 16u);
    EXPECT_EQ(get(b, kOpeningRecordSizeAt, 4), 24u);
    EXPECT_EQ(get(b, kLayoutMajorAt, 2), 1u);
    for (int i = 0; i < 32; ++i) EXPECT_EQ(b[96 + static_cast<size_t>(i)], i * 7 + 1);
    // Sections: arcs right after the header, then openings, then vertices, 8-aligned.
    const size_t arcs = get(b, kArcsOffsetAt, 8), ops = get(b, kOpeningsOffsetAt, 8), verts = get(b, kVerticesOffsetAt, 8);
    EXPECT_EQ(arcs, 128u);
    EXPECT_EQ(ops, arcs + 3 * 112);
    EXPECT_EQ(verts, ops + 3 * 24);
    EXPECT_EQ(b.size(), verts + 13 * 16);
    // Arc records in arc_id order, each with its vertex range.
    uint64_t first = 0;
    for (size_t i = 0; i < 3; ++i) {
        const size_t r = arcs + i * 112;
        EXPECT_EQ(get(b, r, 8), 10 + 5 * i);
        EXPECT_EQ(get(b, r + 8, 8), 700 + i);
        double w_left;
        const uint64_t bits = get(b, r + 16, 8);
        std::memcpy(&w_left, &bits, 8);
        EXPECT_EQ(w_left, 8.0);
        EXPECT_EQ(get(b, r + 96, 8), first);
        first += get(b, r + 104, 4);
    }
    double lon0, lat0;
    const uint64_t lon_bits = get(b, verts, 8), lat_bits = get(b, verts + 8, 8);
    std::memcpy(&lon0, &lon_bits, 8);
    std::memcpy(&lat0, &lat_bits, 8);
    EXPECT_EQ(lon0, kLon);
    EXPECT_EQ(lat0, kLat);
    // Openings: arc index, side, start, end, in the map's order (arc, left first, start).
    EXPECT_EQ(get(b, ops, 4), 0u);
    EXPECT_EQ(get(b, ops + 24, 4), 1u);
    EXPECT_EQ(get(b, ops + 24 + 4, 4), 1u);   // arc 15's left opening first
    EXPECT_EQ(get(b, ops + 48 + 4, 4), 0xFFFFFFFFu);  // then its right one (-1)
    // The CRC itself: the check value of CRC-32/ISO-HDLC.
    const unsigned char check[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
    EXPECT_EQ(crc32_bitwise(check, 9) ^ 0xFFFFFFFFu, 0xCBF43926u);
    EXPECT_EQ(from_blob(b), UT_OK);
}

TEST(MapBlob, EveryTruncationIsTruncated) {
    const Bytes b = small_blob();
    for (size_t n = 0; n < b.size(); ++n) EXPECT_EQ(from_blob(b, n), UT_ERR_MAP_TRUNCATED) << "first " << n << " bytes";
    // Bytes past the blob (a flash partition's padding) are ignored.
    Bytes padded = b;
    padded.resize(b.size() + 4096, 0xFF);
    EXPECT_EQ(from_blob(padded), UT_OK);
}

TEST(MapBlob, EverySingleByteChangeIsRefused) {
    const Bytes b = small_blob();
    for (size_t i = 0; i < b.size(); ++i)
        for (unsigned x : {0x01u, 0x80u, 0xFFu}) {
            Bytes c = b;
            c[i] = static_cast<unsigned char>(c[i] ^ x);
            const ut_status s = from_blob(c);
            EXPECT_NE(s, UT_OK) << "byte " << i << " ^ " << x;
            EXPECT_NE(s, UT_ERR_INTERNAL);
        }
}

TEST(MapBlob, EachMalformedFieldHasItsStatus) {
    const Bytes good = small_blob();
    ASSERT_EQ(from_blob(good), UT_OK);
    const size_t arcs = get(good, kArcsOffsetAt, 8), ops = get(good, kOpeningsOffsetAt, 8);
    const size_t verts = get(good, kVerticesOffsetAt, 8);
    auto with = [&](auto change, bool seal = true) {
        Bytes c = good;
        change(&c);
        if (seal) reseal(&c);
        return from_blob(c);
    };
    // NULL.
    ut_map *m = nullptr;
    size_t need = 0;
    EXPECT_EQ(ut_map_from_blob(nullptr, 100, &m), UT_ERR_NULL_ARGUMENT);
    EXPECT_EQ(ut_map_from_blob(good.data(), good.size(), nullptr), UT_ERR_NULL_ARGUMENT);
    EXPECT_EQ(ut_map_from_blob_memory_size(good.data(), good.size(), nullptr), UT_ERR_NULL_ARGUMENT);
    EXPECT_EQ(ut_map_from_blob_memory_size(nullptr, 0, &need), UT_ERR_NULL_ARGUMENT);
    EXPECT_EQ(ut_map_from_blob_in(good.data(), good.size(), nullptr, 1000, &m), UT_ERR_NULL_ARGUMENT);
    EXPECT_EQ(ut_map_from_blob_in(good.data(), good.size(), &need, 8, nullptr), UT_ERR_NULL_ARGUMENT);
    // Magic, format version.
    EXPECT_EQ(with([](Bytes *c) { (*c)[3] = 'X'; }, false), UT_ERR_MAP_NOT_BLOB);
    const Bytes text = {'P', 'K', 3, 4};
    EXPECT_EQ(from_blob(text), UT_ERR_MAP_NOT_BLOB);
    EXPECT_EQ(with([](Bytes *c) { put(c, kFormatMajorAt, 2, 2); }), UT_ERR_MAP_VERSION);
    EXPECT_EQ(with([](Bytes *c) { put(c, kFormatMajorAt, 2, 0); }), UT_ERR_MAP_VERSION);
    EXPECT_EQ(with([](Bytes *c) { put(c, kFormatMajorAt + 2, 2, 7); }), UT_OK);  // a later minor
    EXPECT_EQ(with([](Bytes *c) { put(c, kFlagsAt, 4, 5); }), UT_OK);            // flags of a later minor
    // Header and total sizes.
    EXPECT_EQ(with([](Bytes *c) { put(c, kHeaderSizeAt, 4, 120); }), UT_ERR_MAP_CORRUPT);
    EXPECT_EQ(with([](Bytes *c) { put(c, kHeaderSizeAt, 4, 132); }), UT_ERR_MAP_CORRUPT);
    EXPECT_EQ(with([](Bytes *c) { put(c, kHeaderSizeAt, 4, 0xFFFFFFF8u); }), UT_ERR_MAP_CORRUPT);
    EXPECT_EQ(with([](Bytes *c) { put(c, kTotalSizeAt, 8, 100); }), UT_ERR_MAP_CORRUPT);
    EXPECT_EQ(with([&](Bytes *c) { put(c, kTotalSizeAt, 8, good.size() + 1); }), UT_ERR_MAP_TRUNCATED);
    EXPECT_EQ(with([](Bytes *c) { put(c, kTotalSizeAt, 8, UINT64_MAX); }), UT_ERR_MAP_TRUNCATED);
    EXPECT_EQ(with([](Bytes *c) { (*c)[kCrcAt] ^= 1; }, false), UT_ERR_MAP_CHECKSUM);
    EXPECT_EQ(with([&](Bytes *c) { (*c)[verts + 3] ^= 0x10; }, false), UT_ERR_MAP_CHECKSUM);
    // The map's layout major.
    EXPECT_EQ(with([](Bytes *c) { put(c, kLayoutMajorAt, 2, 2); }), UT_ERR_MAP_VERSION);
    EXPECT_EQ(with([](Bytes *c) { put(c, kLayoutMinorAt, 2, 9); }), UT_OK);
    // Record sizes, offsets, counts.
    EXPECT_EQ(with([](Bytes *c) { put(c, kArcRecordSizeAt, 4, 104); }), UT_ERR_MAP_CORRUPT);
    EXPECT_EQ(with([](Bytes *c) { put(c, kVertexRecordSizeAt, 4, 12); }), UT_ERR_MAP_CORRUPT);
    EXPECT_EQ(with([](Bytes *c) { put(c, kOpeningRecordSizeAt, 4, 0); }), UT_ERR_MAP_CORRUPT);
    EXPECT_EQ(with([](Bytes *c) { put(c, kArcRecordSizeAt, 4, 0xFFFFFFF8u); }), UT_ERR_MAP_CORRUPT);
    EXPECT_EQ(with([](Bytes *c) { put(c, kArcsOffsetAt, 8, 120); }), UT_ERR_MAP_CORRUPT);     // in the header
    EXPECT_EQ(with([](Bytes *c) { put(c, kArcsOffsetAt, 8, 132); }), UT_ERR_MAP_CORRUPT);     // not 8-aligned
    EXPECT_EQ(with([](Bytes *c) { put(c, kVerticesOffsetAt, 8, UINT64_MAX - 7); }), UT_ERR_MAP_CORRUPT);
    EXPECT_EQ(with([&](Bytes *c) { put(c, kOpeningsOffsetAt, 8, arcs + 8); }), UT_ERR_MAP_CORRUPT);  // overlap
    EXPECT_EQ(with([](Bytes *c) { put(c, kNumArcsAt, 8, 4); }), UT_ERR_MAP_CORRUPT);  // past the arcs: openings
    EXPECT_EQ(with([](Bytes *c) { put(c, kNumVerticesAt, 8, 14); }), UT_ERR_MAP_CORRUPT);  // past the end
    EXPECT_EQ(with([](Bytes *c) { put(c, kNumVerticesAt, 8, uint64_t{1} << 60); }), UT_ERR_MAP_CORRUPT);  // overflow
    EXPECT_EQ(with([](Bytes *c) { put(c, kNumArcsAt, 8, UINT64_MAX / 112 + 2); }), UT_ERR_MAP_CORRUPT);
    EXPECT_EQ(with([](Bytes *c) { put(c, kNumOpeningsAt, 8, UINT64_MAX); }), UT_ERR_MAP_CORRUPT);
    EXPECT_EQ(with([](Bytes *c) { put(c, kNumArcsAt, 8, 0); }), UT_ERR_MAP_EMPTY);
    EXPECT_EQ(with([](Bytes *c) { put(c, kNumVerticesAt, 8, 12); }), UT_ERR_MAP_CORRUPT);  // one vertex not an arc's
    EXPECT_EQ(with([](Bytes *c) { put(c, kNumOpeningsAt, 8, 2); }), UT_OK);  // fewer openings: still a map
    // Arc records.
    EXPECT_EQ(with([&](Bytes *c) { put(c, arcs + 112, 8, 10); }), UT_ERR_MAP_CORRUPT);  // arc ids not ascending
    EXPECT_EQ(with([&](Bytes *c) { put(c, arcs + 112, 8, 9); }), UT_ERR_MAP_CORRUPT);
    EXPECT_EQ(with([&](Bytes *c) { put(c, arcs + 96, 8, 1); }), UT_ERR_MAP_CORRUPT);   // first vertex not 0
    EXPECT_EQ(with([&](Bytes *c) { put(c, arcs + 112 + 96, 8, UINT64_MAX); }), UT_ERR_MAP_CORRUPT);
    EXPECT_EQ(with([&](Bytes *c) { put(c, arcs + 104, 4, 0); }), UT_ERR_MAP_CORRUPT);  // ranges no longer follow
    // Zero vertices, and one, on arc 0 with the other ranges made consistent again (arcs of 3,
    // 5 and 5 vertices).
    for (uint64_t n0 : {0u, 1u}) {
        EXPECT_EQ(with([&](Bytes *c) {
                      put(c, arcs + 104, 4, n0);
                      put(c, arcs + 112 + 96, 8, n0);
                      put(c, arcs + 224 + 96, 8, n0 + 5);
                      put(c, kNumVerticesAt, 8, n0 + 10);
                  }),
                  UT_ERR_MAP_CORRUPT)
            << n0 << " vertices";
    }
    EXPECT_EQ(with([&](Bytes *c) { put(c, arcs + 104, 4, 0xFFFFFFFFu); }), UT_ERR_MAP_CORRUPT);
    EXPECT_EQ(with([&](Bytes *c) { put(c, arcs + 108, 4, 3); }), UT_OK);  // reserved: ignored
    EXPECT_EQ(with([&](Bytes *c) { put_f64(c, arcs + 16, 0.0); }), UT_ERR_MAP_CORRUPT);   // width 0
    EXPECT_EQ(with([&](Bytes *c) { put_f64(c, arcs + 40, NAN); }), UT_ERR_MAP_CORRUPT);   // height NaN
    EXPECT_EQ(with([&](Bytes *c) { put_f64(c, arcs + 48, 1.5); }), UT_ERR_MAP_CORRUPT);   // coverage > 1
    EXPECT_EQ(with([&](Bytes *c) { put_f64(c, arcs + 88, -1.0); }), UT_ERR_MAP_CORRUPT);  // spread < 0
    // Vertices.
    EXPECT_EQ(with([&](Bytes *c) { put_f64(c, verts + 16, NAN); }), UT_ERR_MAP_CORRUPT);
    EXPECT_EQ(with([&](Bytes *c) { put_f64(c, verts + 16, 180.5); }), UT_ERR_MAP_CORRUPT);
    EXPECT_EQ(with([&](Bytes *c) { put_f64(c, verts + 24, -90.01); }), UT_ERR_MAP_CORRUPT);
    EXPECT_EQ(with([&](Bytes *c) { put_f64(c, verts + 24, INFINITY); }), UT_ERR_MAP_CORRUPT);
    EXPECT_EQ(with([&](Bytes *c) { put_f64(c, verts + 16, kLon + 0.2); }), UT_ERR_MAP_CORRUPT);  // 11 km segment
    EXPECT_EQ(with([&](Bytes *c) {  // arc 0 of three equal vertices: one distinct
                  for (int k = 1; k < 3; ++k) std::memcpy(c->data() + verts + 16 * k, c->data() + verts, 16);
              }),
              UT_ERR_MAP_CORRUPT);
    // Openings.
    EXPECT_EQ(with([&](Bytes *c) { put(c, ops, 4, 3); }), UT_ERR_MAP_CORRUPT);      // no such arc
    EXPECT_EQ(with([&](Bytes *c) { put(c, ops + 4, 4, 0); }), UT_ERR_MAP_CORRUPT);  // side 0
    EXPECT_EQ(with([&](Bytes *c) { put(c, ops + 4, 4, 2); }), UT_ERR_MAP_CORRUPT);
    EXPECT_EQ(with([&](Bytes *c) { put_f64(c, ops + 16, -6.0); }), UT_ERR_MAP_CORRUPT);  // end <= start
    EXPECT_EQ(with([&](Bytes *c) { put_f64(c, ops + 16, 600.0); }), UT_ERR_MAP_CORRUPT); // over 500 m wide
    EXPECT_EQ(with([&](Bytes *c) { put_f64(c, ops + 8, NAN); }), UT_ERR_MAP_CORRUPT);
    EXPECT_EQ(with([&](Bytes *c) { put(c, ops + 24 + 4, 4, 0xFFFFFFFFu); }), UT_ERR_MAP_CORRUPT);  // order
    EXPECT_EQ(with([&](Bytes *c) { put(c, ops + 48, 4, 0); }), UT_ERR_MAP_CORRUPT);  // arc index back
    EXPECT_EQ(with([&](Bytes *c) { put(c, ops + 24, 4, 0); }), UT_OK);  // arc 0's too: still in order
}

TEST(MapBlob, TooManyOpeningsOnOneArc) {
    std::vector<TestArc> arcs(1);
    arcs[0].arc_id = 1;
    arcs[0].points = {{kLon, kLat}, {kLon + 0.001, kLat}};
    std::vector<std::vector<double>> storage;
    const std::vector<ut_arc> u = ut_test::to_ut_arcs(arcs, &storage);
    std::vector<ut::map::BlobOpening> o(UT_MAX_OPENINGS_PER_ARC + 1);
    for (size_t k = 0; k < o.size(); ++k)
        o[k].arc_id = 1, o[k].side = 1, o[k].start_m = static_cast<double>(k), o[k].end_m = static_cast<double>(k) + 5.0;
    Bytes blob;
    EXPECT_EQ(ut::map::write_blob(u.data(), 1, o.data(), o.size(), ut::map::BlobMeta{}, &blob), UT_ERR_MAP_CORRUPT);
    o.pop_back();
    ASSERT_EQ(ut::map::write_blob(u.data(), 1, o.data(), o.size(), ut::map::BlobMeta{}, &blob), UT_OK);
    ut_map *m = nullptr;
    ASSERT_EQ(ut_map_from_blob(blob.data(), blob.size(), &m), UT_OK);
    size_t n = 0;
    ut_opening got[UT_MAX_OPENINGS_PER_ARC];
    ASSERT_EQ(ut_map_openings(m, 1, got, UT_MAX_OPENINGS_PER_ARC, &n), UT_OK);
    EXPECT_EQ(n, static_cast<size_t>(UT_MAX_OPENINGS_PER_ARC));
    EXPECT_EQ(got[3].start_m, 3.0);
    ut_map_close(m);
}

TEST(MapBlob, MemoryTooSmallWritesNothing) {
    const Bytes b = small_blob();
    size_t need = 0;
    ASSERT_EQ(ut_map_from_blob_memory_size(b.data(), b.size(), &need), UT_OK);
    std::vector<unsigned char> block(need + 16, 0x3C);
    for (size_t bytes : {size_t{0}, size_t{16}, need / 2, need - 1}) {
        ut_map *m = reinterpret_cast<ut_map *>(&block);
        EXPECT_EQ(ut_map_from_blob_in(b.data(), b.size(), block.data(), bytes, &m), UT_ERR_MEMORY_TOO_SMALL);
        EXPECT_EQ(m, nullptr);
        for (unsigned char x : block) ASSERT_EQ(x, 0x3C) << "written with " << bytes << " bytes";
    }
    ut_map *m = nullptr;
    ASSERT_EQ(ut_map_from_blob_in(b.data(), b.size(), block.data(), need, &m), UT_OK);
    ut_map_close(m);
    EXPECT_STRNE(ut_status_str(UT_ERR_MAP_NOT_BLOB), "unknown status");
    EXPECT_STRNE(ut_status_str(UT_ERR_MAP_TRUNCATED), "unknown status");
    EXPECT_STRNE(ut_status_str(UT_ERR_MAP_CHECKSUM), "unknown status");
}

}  // namespace
