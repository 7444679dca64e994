// libFuzzer target: the SP3 reader.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "ut/gnss/sp3.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    std::istringstream in(std::string(reinterpret_cast<const char *>(data), size));
    ut::gnss::Diagnostics d;
    (void)ut::gnss::parse_sp3(in, &d);
    return 0;
}
