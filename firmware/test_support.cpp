#include "test_support.hpp"

#include <cstdio>
#include <cstdlib>

extern "C" {
void *__real_malloc(std::size_t n);
void *__real_calloc(std::size_t n, std::size_t m);
void *__real_realloc(void *p, std::size_t n);
}

namespace fw_test {

volatile bool counting = false;
long allocations = 0;
std::size_t bytes = 0;

namespace {
int g_passed = 0, g_failed = 0;
void note(std::size_t n) {
    if (counting) ++allocations, bytes += n;
}
}  // namespace

void check(bool ok, const char *what, double value) {
    (ok ? g_passed : g_failed) += 1;
    std::printf("%s %s (%.6g)\n", ok ? "ok  " : "FAIL", what, value);
}

int finish() {
    std::printf("%d passed, %d failed\n", g_passed, g_failed);
    return g_failed == 0 && g_passed > 0 ? 0 : 1;
}

}  // namespace fw_test

extern "C" {
void *__wrap_malloc(std::size_t n) {
    fw_test::note(n);
    return __real_malloc(n);
}
void *__wrap_calloc(std::size_t n, std::size_t m) {
    fw_test::note(n * m);
    return __real_calloc(n, m);
}
void *__wrap_realloc(void *p, std::size_t n) {
    fw_test::note(n);
    return __real_realloc(p, n);
}
}
