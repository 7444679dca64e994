# Needs urbantrench_gnss, which UT_BUILD_TOOLS / UT_BUILD_EXTRACT may leave out.
if(NOT TARGET urbantrench_gnss)
  return()
endif()

ut_add_gtest(gnss_readers_test readers_test.cpp LIBS urbantrench_gnss)
ut_add_gtest(gnss_orbits_test orbits_test.cpp LIBS urbantrench_gnss)

# The parser fuzzers (tests/fuzz, built with clang++), one per reader; each runs briefly as
# a test on the seeds in fuzz_seeds/ (copied to the build tree, where libFuzzer adds what it
# finds).
if(UT_FUZZ_GNSS)
  foreach(pair rinex_obs:obs rinex_nav:nav truth:truth sp3:sp3)
    string(REPLACE ":" ";" pair ${pair})
    list(GET pair 0 name)
    list(GET pair 1 seeds)
    file(COPY ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_seeds/${seeds} DESTINATION ${CMAKE_CURRENT_BINARY_DIR}/fuzz_corpus)
    add_test(NAME gnss_fuzz_${name}
      COMMAND ${UT_FUZZ_BINARY_DIR}/fuzz_${name} -runs=20000 -max_total_time=8 -timeout=10
              -rss_limit_mb=2048 -max_len=4096 ${CMAKE_CURRENT_BINARY_DIR}/fuzz_corpus/${seeds})
  endforeach()
endif()
