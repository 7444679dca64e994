// What the bare-metal test programs share: malloc, calloc and realloc wrapped and counted
// (the programs link with -Wl,--wrap=malloc,calloc,realloc), and the ok / FAIL lines.
#pragma once

#include <cstddef>

namespace fw_test {

extern volatile bool counting;    // count the allocations made while true
extern long allocations;          // calls to malloc, calloc or realloc while counting
extern std::size_t bytes;         // and the bytes they asked for

// Prints "ok   what (value)" or "FAIL what (value)" and counts it.
void check(bool ok, const char *what, double value = 0.0);
// Prints "N passed, M failed"; the program's exit status (0: something passed, nothing failed).
int finish();

}  // namespace fw_test
