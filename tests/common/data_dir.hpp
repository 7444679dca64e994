// Where the real sample data is: $UT_DATA_DIR when set and not empty, else the folder the
// build was configured with (the UT_DATA_DIR definition every test target gets,
// tests/CMakeLists.txt; ../shared/data beside the checkout by default).
#pragma once

#include <cstdlib>
#include <string>

namespace ut_test {

inline std::string data_dir() {
    const char *env = std::getenv("UT_DATA_DIR");
    if (env && *env) return env;
#ifdef UT_DATA_DIR
    return UT_DATA_DIR;
#else
    return "../shared/data";
#endif
}

}  // namespace ut_test
