# Offline GNSS tools: one folder per job (gnss readers and orbits, replay, simulator, report).
file(GLOB ut_tool_dirs LIST_DIRECTORIES true "${CMAKE_CURRENT_SOURCE_DIR}/*")
list(SORT ut_tool_dirs)
foreach(dir ${ut_tool_dirs})
  # common/ is added by the top CMakeLists.txt, before extract/, which uses it too.
  if(IS_DIRECTORY "${dir}" AND EXISTS "${dir}/CMakeLists.txt" AND NOT dir STREQUAL "${CMAKE_CURRENT_SOURCE_DIR}/common")
    add_subdirectory("${dir}")
  endif()
endforeach()
