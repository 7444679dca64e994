# Offline GNSS tools: one folder per job (gnss readers and orbits, replay, simulator, report).
file(GLOB ut_tool_dirs LIST_DIRECTORIES true "${CMAKE_CURRENT_SOURCE_DIR}/*")
list(SORT ut_tool_dirs)
foreach(dir ${ut_tool_dirs})
  if(IS_DIRECTORY "${dir}" AND EXISTS "${dir}/CMakeLists.txt")
    add_subdirectory("${dir}")
  endif()
endforeach()
