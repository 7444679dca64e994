ut_add_gtest(ut_map_test map_open_test.cpp map_openings_test.cpp map_match_test.cpp map_bruteforce_test.cpp map_from_arcs_test.cpp map_region_test.cpp LIBS SQLite::SQLite3 Eigen3::Eigen)
# Its own program: it replaces the global operator new to count allocations.
ut_add_gtest(ut_map_alloc_test map_alloc_test.cpp LIBS SQLite::SQLite3 Eigen3::Eigen)
# Optional: opens a map made by the extractor from the real data (skips without either).
if(TARGET utrench-extract)
  ut_add_gtest(ut_map_extracted_test map_extracted_test.cpp LIBS SQLite::SQLite3 Eigen3::Eigen)
  add_dependencies(ut_map_extracted_test utrench-extract)
  target_compile_definitions(ut_map_extracted_test PRIVATE UT_EXTRACT_EXE="$<TARGET_FILE:utrench-extract>")
endif()

# libFuzzer targets for the SDK's GeoPackage reader, built like tests/gnss's: clang++ on the
# reader's sources directly. fuzz_map_blob takes geometry blobs, fuzz_map_file whole map
# files. Each runs briefly as a test on the seeds in fuzz_seeds/ (blobs and small maps cut
# from a map utrench-extract made of the Helsinki extract), copied to the build tree.
find_program(UT_CLANGXX NAMES clang++ clang++-14)
# Host fuzzers: not in a cross build, whose tests run on the target.
if(UT_CLANGXX AND NOT CMAKE_CROSSCOMPILING)
  get_target_property(ut_map_eigen_inc Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
  set(ut_map_fuzz_flags -std=c++17 -O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined
      -fno-sanitize-recover=undefined -DEIGEN_MPL2_ONLY -I${PROJECT_SOURCE_DIR}/sdk -I${PROJECT_SOURCE_DIR}/sdk/core/include
      -I${PROJECT_SOURCE_DIR}/include -I${PROJECT_BINARY_DIR}/generated)
  foreach(inc ${ut_map_eigen_inc})
    list(APPEND ut_map_fuzz_flags -isystem ${inc})
  endforeach()
  set(ut_map_fuzz_objs)
  foreach(src map/gpkg_geometry.cpp map/map_reader.cpp map/map_arcs.cpp map/map_index.cpp core/geodesy.cpp)
    get_filename_component(stem ${src} NAME_WE)
    set(obj ${CMAKE_CURRENT_BINARY_DIR}/fuzz_obj/${stem}.o)
    add_custom_command(OUTPUT ${obj}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/fuzz_obj
      COMMAND ${UT_CLANGXX} ${ut_map_fuzz_flags} -fsanitize=fuzzer-no-link -c ${PROJECT_SOURCE_DIR}/sdk/${src} -o ${obj}
      DEPENDS ${PROJECT_SOURCE_DIR}/sdk/${src} ${PROJECT_BINARY_DIR}/generated/map/trench_map_schema.h
              ${UT_FUZZ_HEADER_DEPENDS}
      IMPLICIT_DEPENDS CXX ${PROJECT_SOURCE_DIR}/sdk/${src} VERBATIM)
    list(APPEND ut_map_fuzz_objs ${obj})
  endforeach()
  set(ut_map_fuzzers)
  foreach(name blob file)
    set(exe ${CMAKE_CURRENT_BINARY_DIR}/fuzz_map_${name})
    add_custom_command(OUTPUT ${exe}
      COMMAND ${UT_CLANGXX} ${ut_map_fuzz_flags} -fsanitize=fuzzer ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_map_${name}.cpp
              ${ut_map_fuzz_objs} -lsqlite3 -o ${exe}
      DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_map_${name}.cpp ${ut_map_fuzz_objs} ${UT_FUZZ_HEADER_DEPENDS}
      IMPLICIT_DEPENDS CXX ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_map_${name}.cpp VERBATIM)
    list(APPEND ut_map_fuzzers ${exe})
    file(COPY ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_seeds/${name} DESTINATION ${CMAKE_CURRENT_BINARY_DIR}/fuzz_corpus)
  endforeach()
  add_custom_target(map_fuzzers ALL DEPENDS ${ut_map_fuzzers})
  add_test(NAME map_fuzz_blob
    COMMAND ${CMAKE_CURRENT_BINARY_DIR}/fuzz_map_blob -runs=20000 -max_total_time=8 -timeout=10
            -rss_limit_mb=2048 -max_len=4096 ${CMAKE_CURRENT_BINARY_DIR}/fuzz_corpus/blob)
  # Whole files: fewer runs, each writes and opens a small GeoPackage.
  add_test(NAME map_fuzz_file
    COMMAND ${CMAKE_CURRENT_BINARY_DIR}/fuzz_map_file -runs=3000 -max_total_time=10 -timeout=10
            -rss_limit_mb=2048 -max_len=65536 ${CMAKE_CURRENT_BINARY_DIR}/fuzz_corpus/file)
elseif(NOT CMAKE_CROSSCOMPILING)
  message(STATUS "clang++ not found: the map reader fuzz targets are not built")
endif()
# map_region_test keeps its 50,000-arc GeoPackage here between its tests' processes.
target_compile_definitions(ut_map_test PRIVATE UT_MAP_TEST_CACHE_DIR="${CMAKE_CURRENT_BINARY_DIR}")
