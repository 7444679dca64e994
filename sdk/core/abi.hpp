// Reading the caller's versioned structs (struct_size first; ut.h "Binary compatibility").
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

#include "urbantrench/ut.h"

namespace ut::abi {

// The struct_size a caller put at the start of its struct.
inline uint32_t struct_size_of(const void *caller_struct) {
    uint32_t size;
    std::memcpy(&size, caller_struct, sizeof size);
    return size;
}

// Checks a caller's struct_size against the sizes this library knows, versions[0] the first
// (V1) and versions[n - 1] this library's sizeof, ascending. On UT_OK, *readable is the number
// of bytes to read: the largest known version not above struct_size (a size between two
// versions reads the older one; a field only partly inside struct_size is not read).
// Refused: 0, below V1, above UT_STRUCT_SIZE_MAX, or a non-zero byte beyond this library's
// sizeof (a newer caller set a field this library does not know).
inline ut_status check_struct_size(const void *caller_struct, const size_t *versions, size_t n,
                                   size_t *readable) {
    const uint32_t size = struct_size_of(caller_struct);
    if (n == 0 || size == 0 || size < versions[0] || size > UT_STRUCT_SIZE_MAX) return UT_ERR_STRUCT_VERSION;
    const size_t known = versions[n - 1];
    const unsigned char *bytes = static_cast<const unsigned char *>(caller_struct);
    for (size_t i = known; i < size; ++i) {
        if (bytes[i] != 0) return UT_ERR_STRUCT_VERSION;
    }
    size_t r = versions[0];
    for (size_t v = 0; v < n; ++v) {
        if (versions[v] <= size) r = versions[v];
    }
    *readable = r;
    return UT_OK;
}

// *out = the caller's struct as this library's T: the caller's bytes where its version has
// them, the defaults already in *out for the rest; out->struct_size = sizeof(T).
template <typename T>
ut_status read_versioned(const T &caller, const size_t *versions, size_t n, T *out) {
    size_t readable = 0;
    const ut_status s = check_struct_size(&caller, versions, n, &readable);
    if (s != UT_OK) return s;
    std::memcpy(static_cast<void *>(out), &caller, readable < sizeof(T) ? readable : sizeof(T));
    out->struct_size = static_cast<uint32_t>(sizeof(T));
    return UT_OK;
}

// Zero check of reserved fields a caller passes in.
inline bool all_zero(const void *p, size_t n) {
    const unsigned char *b = static_cast<const unsigned char *>(p);
    for (size_t i = 0; i < n; ++i) {
        if (b[i] != 0) return false;
    }
    return true;
}

}  // namespace ut::abi
