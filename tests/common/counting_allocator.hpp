// A counting allocator for the tests that prove a call allocates nothing. Include it in
// exactly ONE translation unit of a test binary: it replaces the global operator new and
// delete (and, with UT_COUNT_MALLOC_TOO defined before the include and outside the
// sanitizers, malloc/calloc/realloc too). Set g_counting around the calls under test and
// read g_allocations.
#pragma once

#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<long> g_allocations{0};
std::atomic<bool> g_counting{false};
void note() {
    if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

void *operator new(std::size_t n) {
    note();
    if (void *p = std::malloc(n ? n : 1)) return p;
    throw std::bad_alloc();
}
void *operator new[](std::size_t n) {
    note();
    if (void *p = std::malloc(n ? n : 1)) return p;
    throw std::bad_alloc();
}
void *operator new(std::size_t n, const std::nothrow_t &) noexcept {
    note();
    return std::malloc(n ? n : 1);
}
void *operator new[](std::size_t n, const std::nothrow_t &) noexcept {
    note();
    return std::malloc(n ? n : 1);
}
// These deletes pair with the news above, which take their memory from malloc.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void operator delete(void *p) noexcept {
    std::free(p);
}
void operator delete[](void *p) noexcept {
    std::free(p);
}
void operator delete(void *p, std::size_t) noexcept {
    std::free(p);
}
void operator delete[](void *p, std::size_t) noexcept {
    std::free(p);
}

#if defined(__SANITIZE_ADDRESS__)
#define UT_COUNT_MALLOC 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define UT_COUNT_MALLOC 0
#endif
#endif
#ifndef UT_COUNT_MALLOC
#ifdef UT_COUNT_MALLOC_TOO
#define UT_COUNT_MALLOC 1
#else
#define UT_COUNT_MALLOC 0
#endif
#endif

#if UT_COUNT_MALLOC
// glibc's own entry points, so that Eigen's aligned malloc and any C allocation count too.
extern "C" void *__libc_malloc(std::size_t);
extern "C" void *__libc_calloc(std::size_t, std::size_t);
extern "C" void *__libc_realloc(void *, std::size_t);
extern "C" void *malloc(std::size_t n) {
    note();
    return __libc_malloc(n);
}
extern "C" void *calloc(std::size_t a, std::size_t b) {
    note();
    return __libc_calloc(a, b);
}
extern "C" void *realloc(void *p, std::size_t n) {
    note();
    return __libc_realloc(p, n);
}
#endif
