# Needs urbantrench_gnss, which UT_BUILD_TOOLS / UT_BUILD_EXTRACT may leave out.
if(NOT TARGET urbantrench_gnss)
  return()
endif()

ut_add_gtest(gnss_readers_test readers_test.cpp LIBS urbantrench_gnss)
ut_add_gtest(gnss_orbits_test orbits_test.cpp LIBS urbantrench_gnss)

# libFuzzer targets, one per parser, built with clang++ whatever the main compiler is
# (libFuzzer exists only in clang), from the parser sources directly. Each runs
# briefly as a test on the seeds in fuzz_seeds/ (copied to the build tree, where
# libFuzzer adds what it finds).
find_program(UT_CLANGXX NAMES clang++ clang++-14)
if(UT_CLANGXX)
  set(ut_fuzz_lib_sources ${UT_GNSS_PARSER_SOURCES}
      ${PROJECT_SOURCE_DIR}/tools/gnss/src/ephemeris.cpp
      ${PROJECT_SOURCE_DIR}/tools/gnss/src/corrections.cpp
      ${PROJECT_SOURCE_DIR}/sdk/core/geodesy.cpp)
  get_target_property(ut_eigen_inc Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
  set(ut_fuzz_flags -std=c++17 -O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined
      -fno-sanitize-recover=undefined -I${UT_GNSS_INCLUDE_DIR} -I${PROJECT_SOURCE_DIR}/sdk/core/include)
  foreach(inc ${ut_eigen_inc})
    list(APPEND ut_fuzz_flags -isystem ${inc})
  endforeach()
  set(ut_fuzz_objs)
  foreach(src ${ut_fuzz_lib_sources})
    get_filename_component(stem ${src} NAME_WE)
    set(obj ${CMAKE_CURRENT_BINARY_DIR}/fuzz_obj/${stem}.o)
    add_custom_command(OUTPUT ${obj}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/fuzz_obj
      COMMAND ${UT_CLANGXX} ${ut_fuzz_flags} -fsanitize=fuzzer-no-link -c ${src} -o ${obj}
      DEPENDS ${src} ${UT_FUZZ_HEADER_DEPENDS} IMPLICIT_DEPENDS CXX ${src} VERBATIM)
    list(APPEND ut_fuzz_objs ${obj})
  endforeach()
  set(ut_fuzzers)
  foreach(name rinex_obs rinex_nav truth sp3)
    set(exe ${CMAKE_CURRENT_BINARY_DIR}/fuzz_${name})
    add_custom_command(OUTPUT ${exe}
      COMMAND ${UT_CLANGXX} ${ut_fuzz_flags} -fsanitize=fuzzer ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${name}.cpp
              ${ut_fuzz_objs} -o ${exe}
      DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${name}.cpp ${ut_fuzz_objs} ${UT_FUZZ_HEADER_DEPENDS}
      IMPLICIT_DEPENDS CXX ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${name}.cpp VERBATIM)
    list(APPEND ut_fuzzers ${exe})
  endforeach()
  add_custom_target(gnss_fuzzers ALL DEPENDS ${ut_fuzzers})
  foreach(pair rinex_obs:obs rinex_nav:nav truth:truth sp3:sp3)
    string(REPLACE ":" ";" pair ${pair})
    list(GET pair 0 name)
    list(GET pair 1 seeds)
    file(COPY ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_seeds/${seeds} DESTINATION ${CMAKE_CURRENT_BINARY_DIR}/fuzz_corpus)
    add_test(NAME gnss_fuzz_${name}
      COMMAND ${CMAKE_CURRENT_BINARY_DIR}/fuzz_${name} -runs=20000 -max_total_time=8 -timeout=10
              -rss_limit_mb=2048 -max_len=4096 ${CMAKE_CURRENT_BINARY_DIR}/fuzz_corpus/${seeds})
  endforeach()
else()
  message(STATUS "clang++ not found: the GNSS parser fuzz targets are not built")
endif()
