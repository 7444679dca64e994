// The UTB trench map blob (docs/map-blob.md): the byte layout shared by the reader
// (map_blob.cpp, also in the firmware core) and the writer (map_blob_write.cpp, host only).
// Every field is little-endian and read or written byte by byte, so neither side depends
// on the host's byte order or on the blob's alignment (no casted pointer is dereferenced).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

namespace ut::map::blob {

// 0x89 'U' 'T' 'B' '\r' '\n' 0x1A '\n': a high byte first (not text), then CR LF, ^Z and LF,
// which a text-mode transfer or a truncation at ^Z would change (PNG's signature's trick).
inline constexpr unsigned char kMagic[8] = {0x89, 0x55, 0x54, 0x42, 0x0D, 0x0A, 0x1A, 0x0A};

inline constexpr uint16_t kFormatMajor = 1;
inline constexpr uint16_t kFormatMinor = 0;

// Sizes of format 1.0; a later minor may make the header and the records longer (a reader
// reads the fields it knows at the offsets below and skips the rest, by the sizes the header
// gives), never shorter.
inline constexpr uint32_t kHeaderSize = 128;
inline constexpr uint32_t kArcRecordSize = 112;
inline constexpr uint32_t kVertexRecordSize = 16;
inline constexpr uint32_t kOpeningRecordSize = 24;
// Sections start at a multiple of this (from the blob's first byte): a firmware that maps the
// blob may read doubles in place on a little-endian target if the blob itself is so aligned.
inline constexpr uint64_t kSectionAlign = 8;

// Header fields: offsets from the blob's first byte.
namespace header {
inline constexpr size_t kMagicAt = 0;              // u8[8]
inline constexpr size_t kFormatMajorAt = 8;        // u16
inline constexpr size_t kFormatMinorAt = 10;       // u16
inline constexpr size_t kHeaderSizeAt = 12;        // u32
inline constexpr size_t kTotalSizeAt = 16;         // u64
inline constexpr size_t kCrcAt = 24;               // u32, CRC-32 of [0, total) with these 4 bytes as zero
inline constexpr size_t kFlagsAt = 28;             // u32, 0 in 1.0 (ignored by 1.0 readers)
inline constexpr size_t kNumArcsAt = 32;           // u64
inline constexpr size_t kNumVerticesAt = 40;       // u64
inline constexpr size_t kNumOpeningsAt = 48;       // u64
inline constexpr size_t kArcsOffsetAt = 56;        // u64
inline constexpr size_t kVerticesOffsetAt = 64;    // u64
inline constexpr size_t kOpeningsOffsetAt = 72;    // u64
inline constexpr size_t kArcRecordSizeAt = 80;     // u32
inline constexpr size_t kVertexRecordSizeAt = 84;  // u32
inline constexpr size_t kOpeningRecordSizeAt = 88; // u32
inline constexpr size_t kLayoutMajorAt = 92;       // u16, trench map layout (schema/trench_map.sql)
inline constexpr size_t kLayoutMinorAt = 94;       // u16
inline constexpr size_t kSourceSha256At = 96;      // u8[32], SHA-256 of the source GeoPackage, or zeros
}  // namespace header

// Arc record fields: offsets from the record's first byte.
namespace arc {
inline constexpr size_t kArcIdAt = 0;        // i64, strictly ascending over the records
inline constexpr size_t kSourceIdAt = 8;     // i64
inline constexpr size_t kWLeftAt = 16;       // f64, then w_right, h_left, h_right, coverage_left,
                                             // coverage_right, w_left_spread, w_right_spread,
                                             // h_left_spread, h_right_spread: ten f64 in all
inline constexpr size_t kFirstVertexAt = 96; // u64, arc i's first vertex record
inline constexpr size_t kNumVerticesAt = 104;// u32
inline constexpr size_t kReservedAt = 108;   // u32, 0 (ignored by 1.0 readers)
}  // namespace arc

// Vertex record: f64 longitude at 0, f64 latitude at 8 (WGS84 degrees).
// Opening record: u32 arc index at 0, i32 side at 4 (+1 left, -1 right), f64 start_m at 8,
// f64 end_m at 16.

inline uint16_t load_u16(const unsigned char *p) {
    return static_cast<uint16_t>(p[0] | (p[1] << 8));
}
inline uint32_t load_u32(const unsigned char *p) {
    return static_cast<uint32_t>(p[0]) | (static_cast<uint32_t>(p[1]) << 8) | (static_cast<uint32_t>(p[2]) << 16) |
           (static_cast<uint32_t>(p[3]) << 24);
}
inline uint64_t load_u64(const unsigned char *p) {
    return static_cast<uint64_t>(load_u32(p)) | (static_cast<uint64_t>(load_u32(p + 4)) << 32);
}
inline int64_t load_i64(const unsigned char *p) {
    const uint64_t u = load_u64(p);
    int64_t v;
    std::memcpy(&v, &u, sizeof v);
    return v;
}
inline int32_t load_i32(const unsigned char *p) {
    const uint32_t u = load_u32(p);
    int32_t v;
    std::memcpy(&v, &u, sizeof v);
    return v;
}
// An IEEE 754 binary64 (the only double the SDK's targets have) from its little-endian bytes.
inline double load_f64(const unsigned char *p) {
    static_assert(sizeof(double) == 8, "IEEE 754 binary64");
    const uint64_t u = load_u64(p);
    double v;
    std::memcpy(&v, &u, sizeof v);
    return v;
}

inline void store_u16(unsigned char *p, uint16_t v) {
    p[0] = static_cast<unsigned char>(v & 0xFF);
    p[1] = static_cast<unsigned char>(v >> 8);
}
inline void store_u32(unsigned char *p, uint32_t v) {
    for (int i = 0; i < 4; ++i) p[i] = static_cast<unsigned char>((v >> (8 * i)) & 0xFF);
}
inline void store_u64(unsigned char *p, uint64_t v) {
    for (int i = 0; i < 8; ++i) p[i] = static_cast<unsigned char>((v >> (8 * i)) & 0xFF);
}
inline void store_i64(unsigned char *p, int64_t v) {
    uint64_t u;
    std::memcpy(&u, &v, sizeof u);
    store_u64(p, u);
}
inline void store_i32(unsigned char *p, int32_t v) {
    uint32_t u;
    std::memcpy(&u, &v, sizeof u);
    store_u32(p, u);
}
inline void store_f64(unsigned char *p, double v) {
    uint64_t u;
    std::memcpy(&u, &v, sizeof u);
    store_u64(p, u);
}

// CRC-32 (ISO-HDLC: the zlib / PNG / Ethernet one; reflected polynomial 0xEDB88320, initial
// and final XOR 0xFFFFFFFF; "123456789" -> 0xCBF43926), byte-wise with a 1 KiB table computed
// at compile time (no library: the firmware core has none to link).
struct Crc32Table {
    uint32_t entry[256];
};
inline constexpr Crc32Table make_crc32_table() {
    Crc32Table t{};
    for (uint32_t n = 0; n < 256; ++n) {
        uint32_t c = n;
        for (int k = 0; k < 8; ++k) c = (c & 1u) != 0 ? 0xEDB88320u ^ (c >> 1) : c >> 1;
        t.entry[n] = c;
    }
    return t;
}
inline constexpr Crc32Table kCrc32Table = make_crc32_table();

// Continues a CRC over more bytes: crc32_update(0xFFFFFFFF, ...) ... then XOR 0xFFFFFFFF.
inline uint32_t crc32_update(uint32_t crc, const unsigned char *p, size_t n) {
    for (size_t i = 0; i < n; ++i) crc = kCrc32Table.entry[(crc ^ p[i]) & 0xFFu] ^ (crc >> 8);
    return crc;
}

// The blob's checksum: CRC-32 of bytes [0, total), the checksum field read as four zeros.
// total >= header::kCrcAt + 4.
inline uint32_t blob_crc32(const unsigned char *p, size_t total) {
    static const unsigned char kZeros[4] = {0, 0, 0, 0};
    uint32_t crc = 0xFFFFFFFFu;
    crc = crc32_update(crc, p, header::kCrcAt);
    crc = crc32_update(crc, kZeros, 4);
    crc = crc32_update(crc, p + header::kCrcAt + 4, total - header::kCrcAt - 4);
    return crc ^ 0xFFFFFFFFu;
}

}  // namespace ut::map::blob
