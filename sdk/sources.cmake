# The SDK's sources: the one place a new .cpp of sdk/ is named. Absolute paths, so that each
# consumer includes this file rather than keeping a list of its own:
#   sdk/CMakeLists.txt       the SDK, UT_SDK_SOURCES;
#   firmware/CMakeLists.txt  the bare-metal core, UT_SDK_NO_SQLITE_SOURCES (no GeoPackage reader);
#   tests/abi/CMakeLists.txt a copy without the sanitizers, UT_SDK_SOURCES.
set(ut_sdk_dir "${CMAKE_CURRENT_LIST_DIR}")

# Everything but the GeoPackage reader: the C API's status strings, geodesy, the trench,
# the solver, integrity, evidence, and of the map the arcs' C API, the blob's reader, checks,
# index and openings.
set(UT_SDK_NO_SQLITE_SOURCES
  ${ut_sdk_dir}/core/geodesy.cpp
  ${ut_sdk_dir}/core/status.cpp
  ${ut_sdk_dir}/trench/api_trench.cpp
  ${ut_sdk_dir}/trench/trench.cpp
  ${ut_sdk_dir}/solve/across_epochs.cpp
  ${ut_sdk_dir}/solve/atmosphere.cpp
  ${ut_sdk_dir}/solve/config.cpp
  ${ut_sdk_dir}/solve/epoch_input.cpp
  ${ut_sdk_dir}/solve/least_squares.cpp
  ${ut_sdk_dir}/solve/mixture.cpp
  ${ut_sdk_dir}/solve/modes.cpp
  ${ut_sdk_dir}/solve/report.cpp
  ${ut_sdk_dir}/solve/solver.cpp
  ${ut_sdk_dir}/integrity/fde.cpp
  ${ut_sdk_dir}/integrity/monitor.cpp
  ${ut_sdk_dir}/integrity/protection.cpp
  ${ut_sdk_dir}/integrity/statistics.cpp
  ${ut_sdk_dir}/evidence/cn0_reference.cpp
  ${ut_sdk_dir}/evidence/epoch_memory.cpp
  ${ut_sdk_dir}/map/map_api.cpp
  ${ut_sdk_dir}/map/map_arcs.cpp
  ${ut_sdk_dir}/map/map_blob.cpp
  ${ut_sdk_dir}/map/map_index.cpp
  ${ut_sdk_dir}/map/map_openings.cpp)

# The GeoPackage reader (SQLite): ut_map_open, ut_map_open_region; and the blob writer, which
# reads its map through it.
set(UT_SDK_GPKG_SOURCES
  ${ut_sdk_dir}/map/gpkg_geometry.cpp
  ${ut_sdk_dir}/map/map_blob_write.cpp
  ${ut_sdk_dir}/map/map_open.cpp
  ${ut_sdk_dir}/map/map_reader.cpp)

# All of them, in path order (the order of the objects in the archive).
set(UT_SDK_SOURCES ${UT_SDK_NO_SQLITE_SOURCES} ${UT_SDK_GPKG_SOURCES})
list(SORT UT_SDK_SOURCES)
# Private to the SDK and its own tests; core/include (geodesy, angles) is also shared with the
# tools through urbantrench_core_internal, and map/include (the UTB blob writer) with the
# extractor through urbantrench_map_blob_internal.
set(UT_SDK_PRIVATE_INCLUDE_DIRS ${ut_sdk_dir} ${ut_sdk_dir}/core/include ${ut_sdk_dir}/map/include)
