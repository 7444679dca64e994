# urbantrench_gnss's sources, for tools/gnss/CMakeLists.txt and the parser fuzzers of
# tests/fuzz (which compile them with clang and libFuzzer). Absolute paths.
set(UT_GNSS_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/src/corrections.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/ephemeris.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/rinex_nav.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/rinex_obs.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/sp3.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/text_fields.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/truth.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/types.cpp)
set(UT_GNSS_INCLUDE_DIR ${CMAKE_CURRENT_LIST_DIR}/include)
