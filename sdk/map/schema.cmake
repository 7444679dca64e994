# Embeds schema/trench_map.sql into the SDK, so that the map reader checks a map's
# tables against the very file utrench-extract creates them from (one source of truth).
# Included from sdk/CMakeLists.txt (and firmware/CMakeLists.txt, which sets UT_SCHEMA_ROOT to
# the repository); writes ${PROJECT_BINARY_DIR}/generated/map/trench_map_schema.h.
if(NOT UT_SCHEMA_ROOT)
  set(UT_SCHEMA_ROOT "${PROJECT_SOURCE_DIR}")
endif()
set(UT_SCHEMA_SQL_FILE "${UT_SCHEMA_ROOT}/schema/trench_map.sql")
set_property(DIRECTORY "${PROJECT_SOURCE_DIR}" APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${UT_SCHEMA_SQL_FILE}")
file(READ "${UT_SCHEMA_SQL_FILE}" UT_SCHEMA_SQL)
if(UT_SCHEMA_SQL MATCHES "\\)ut_schema_sql\"")
  message(FATAL_ERROR "schema/trench_map.sql contains the raw-string delimiter used to embed it")
endif()
# The supported layout is the one the schema file declares in its first line.
if(NOT UT_SCHEMA_SQL MATCHES "layout ([0-9]+)\\.([0-9]+)")
  message(FATAL_ERROR "schema/trench_map.sql must declare 'layout MAJOR.MINOR' in its header comment")
endif()
set(UT_SCHEMA_LAYOUT_MAJOR "${CMAKE_MATCH_1}")
set(UT_SCHEMA_LAYOUT_MINOR "${CMAKE_MATCH_2}")
configure_file("${CMAKE_CURRENT_LIST_DIR}/trench_map_schema.h.in"
               "${PROJECT_BINARY_DIR}/generated/map/trench_map_schema.h" @ONLY)
