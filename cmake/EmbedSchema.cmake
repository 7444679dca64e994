# ut_embed_schema(HEADER): writes HEADER from schema/trench_map.sql (cmake/trench_map_schema.h.in),
# so that the map's tables have one source of truth: utrench-extract creates a map's tables
# from ut::map_schema::kSql and the SDK's map reader checks a map against the same text and
# against the layout (kLayoutMajor, kLayoutMinor) its header comment declares. Written at
# configure time, with the SQL file a configure dependency: an edit to it reconfigures.
# Included by sdk/ and extract/, and by the projects of their own firmware/ and tests/fuzz/.
get_filename_component(UT_EMBED_SCHEMA_ROOT "${CMAKE_CURRENT_LIST_DIR}/.." ABSOLUTE)

function(ut_embed_schema header)
  set(sql_file "${UT_EMBED_SCHEMA_ROOT}/schema/trench_map.sql")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${sql_file}")
  file(READ "${sql_file}" UT_SCHEMA_SQL)
  if(UT_SCHEMA_SQL MATCHES "\\)ut_schema_sql\"")
    message(FATAL_ERROR "schema/trench_map.sql contains the raw-string delimiter used to embed it")
  endif()
  # The supported layout is the one the schema file declares in its first line.
  if(NOT UT_SCHEMA_SQL MATCHES "layout ([0-9]+)\\.([0-9]+)")
    message(FATAL_ERROR "schema/trench_map.sql must declare 'layout MAJOR.MINOR' in its header comment")
  endif()
  set(UT_SCHEMA_LAYOUT_MAJOR "${CMAKE_MATCH_1}")
  set(UT_SCHEMA_LAYOUT_MINOR "${CMAKE_MATCH_2}")
  configure_file("${UT_EMBED_SCHEMA_ROOT}/cmake/trench_map_schema.h.in" "${header}" @ONLY)
endfunction()
