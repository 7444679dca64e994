#include "map/gpkg_geometry.hpp"

#include <cmath>
#include <cstring>

namespace ut::map {
namespace {

// Reads fixed-size numbers in either byte order, without assuming the host's.
class ByteReader {
  public:
    ByteReader(const uint8_t *data, size_t size) : data_(data), size_(size) {}

    size_t remaining() const { return size_ - pos_; }
    bool skip(size_t n) {
        if (remaining() < n) return false;
        pos_ += n;
        return true;
    }
    bool u8(uint8_t *v) {
        if (remaining() < 1) return false;
        *v = data_[pos_++];
        return true;
    }
    bool u32(bool little_endian, uint32_t *v) {
        uint64_t raw = 0;
        if (!read_raw(4, little_endian, &raw)) return false;
        *v = static_cast<uint32_t>(raw);
        return true;
    }
    bool f64(bool little_endian, double *v) {
        uint64_t raw = 0;
        if (!read_raw(8, little_endian, &raw)) return false;
        std::memcpy(v, &raw, sizeof raw);
        return true;
    }

  private:
    bool read_raw(size_t n, bool little_endian, uint64_t *v) {
        if (remaining() < n) return false;
        uint64_t r = 0;
        for (size_t i = 0; i < n; ++i) {
            const uint64_t byte = data_[pos_ + (little_endian ? n - 1 - i : i)];
            r = (r << 8) | byte;
        }
        pos_ += n;
        *v = r;
        return true;
    }

    const uint8_t *data_;
    size_t size_;
    size_t pos_ = 0;
};

}  // namespace

GeometryError parse_gpkg_linestring(const uint8_t *blob, size_t size, GpkgLineString *out,
                                    uint32_t max_points) {
    out->points.clear();
    if (blob == nullptr) return GeometryError::kTooShort;
    ByteReader in(blob, size);
    uint8_t magic_g = 0, magic_p = 0, version = 0, flags = 0;
    if (!in.u8(&magic_g) || !in.u8(&magic_p) || !in.u8(&version) || !in.u8(&flags))
        return GeometryError::kTooShort;
    if (magic_g != 'G' || magic_p != 'P') return GeometryError::kBadMagic;
    if (version != 0) return GeometryError::kBadVersion;
    // flags: bits 7-6 reserved, 5 extended type, 4 empty, 3-1 envelope code, 0 byte order.
    if ((flags & 0xC0u) != 0 || (flags & 0x20u) != 0) return GeometryError::kBadFlags;
    const bool header_le = (flags & 0x01u) != 0;
    const unsigned envelope_code = (flags >> 1) & 0x07u;
    static constexpr size_t kEnvelopeDoubles[] = {0, 4, 6, 6, 8};
    if (envelope_code > 4) return GeometryError::kBadFlags;
    uint32_t srs_raw = 0;
    if (!in.u32(header_le, &srs_raw)) return GeometryError::kTooShort;
    out->srs_id = static_cast<int32_t>(srs_raw);
    if (!in.skip(8 * kEnvelopeDoubles[envelope_code])) return GeometryError::kTooShort;
    if ((flags & 0x10u) != 0) return GeometryError::kEmpty;

    uint8_t wkb_order = 0;
    if (!in.u8(&wkb_order)) return GeometryError::kTooShort;
    if (wkb_order > 1) return GeometryError::kBadFlags;
    const bool wkb_le = wkb_order == 1;
    uint32_t type = 0;
    if (!in.u32(wkb_le, &type)) return GeometryError::kTooShort;
    // ISO WKB encodes Z/M in the thousands; EWKB (PostGIS, some writers) in the high bits.
    bool has_z = (type & 0x80000000u) != 0;
    bool has_m = (type & 0x40000000u) != 0;
    const bool has_srid = (type & 0x20000000u) != 0;
    type &= 0x0FFFFFFFu;
    if (type >= 1000 && type < 4000 && !has_z && !has_m) {
        const uint32_t dims = type / 1000;
        has_z = dims == 1 || dims == 3;
        has_m = dims == 2 || dims == 3;
        type %= 1000;
    }
    if (type != 2) return GeometryError::kNotLineString;
    if (has_srid && !in.skip(4)) return GeometryError::kTooShort;
    uint32_t num_points = 0;
    if (!in.u32(wkb_le, &num_points)) return GeometryError::kTooShort;
    const size_t doubles_per_point = 2u + (has_z ? 1u : 0u) + (has_m ? 1u : 0u);
    // Checked before reserving so a corrupt count cannot ask for gigabytes.
    if (num_points > in.remaining() / (8 * doubles_per_point)) return GeometryError::kTooShort;
    if (in.remaining() != num_points * 8 * doubles_per_point) return GeometryError::kTrailingBytes;
    if (num_points < 2) return GeometryError::kTooFewPoints;
    if (num_points > max_points) return GeometryError::kTooManyPoints;
    out->points.reserve(num_points);
    for (uint32_t i = 0; i < num_points; ++i) {
        double x = 0.0, y = 0.0, ignored = 0.0;
        in.f64(wkb_le, &x);
        in.f64(wkb_le, &y);
        for (size_t k = 2; k < doubles_per_point; ++k) in.f64(wkb_le, &ignored);
        if (!(x >= -180.0 && x <= 180.0 && y >= -90.0 && y <= 90.0)) return GeometryError::kBadCoordinate;
        out->points.push_back({x, y});
    }
    return GeometryError::kNone;
}

const char *geometry_error_str(GeometryError error) {
    switch (error) {
        case GeometryError::kNone:
            return "no error";
        case GeometryError::kTooShort:
            return "blob ends early";
        case GeometryError::kBadMagic:
            return "no GP magic";
        case GeometryError::kBadVersion:
            return "unsupported GeoPackage binary version";
        case GeometryError::kBadFlags:
            return "invalid flags";
        case GeometryError::kEmpty:
            return "empty geometry";
        case GeometryError::kNotLineString:
            return "not a LineString";
        case GeometryError::kTooFewPoints:
            return "fewer than two points";
        case GeometryError::kTrailingBytes:
            return "bytes after the last point";
        case GeometryError::kBadCoordinate:
            return "coordinate not finite or out of range";
        case GeometryError::kTooManyPoints:
            return "more points than allowed";
    }
    return "unknown geometry error";
}

}  // namespace ut::map
