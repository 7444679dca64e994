# The SDK links only Eigen and SQLite. Its sources are listed in sources.cmake, which the
# firmware build and tests/abi include too.
include(${CMAKE_CURRENT_SOURCE_DIR}/sources.cmake)
# Static: the tests and tools link it and reach the SDK's internals (sdk/*.hpp).
add_library(urbantrench_sdk STATIC ${UT_SDK_SOURCES})
add_library(UrbanTrench::sdk ALIAS urbantrench_sdk)
# C++17 inside; its interface is ut.h, C99, so nothing is asked of a consumer.
target_compile_features(urbantrench_sdk PRIVATE cxx_std_17)
# Only what ut.h marks UT_API is public; everything else is hidden (ut.h "Binary compatibility").
set_target_properties(urbantrench_sdk PROPERTIES OUTPUT_NAME urbantrench EXPORT_NAME sdk
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
  C_VISIBILITY_PRESET hidden CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(urbantrench_sdk
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${UT_SDK_PRIVATE_INCLUDE_DIRS} ${PROJECT_BINARY_DIR}/generated)
# No Threads: the SDK starts no thread and takes no lock (ut.h "Threads": a map handle is
# immutable once open, one solver per thread).
target_link_libraries(urbantrench_sdk PRIVATE Eigen3::Eigen SQLite::SQLite3)
# The archive is C++: a C-only consumer (linked by the C compiler driver) needs the C++
# runtime too. It is what the C++ driver links beyond the C driver (GCC: stdc++ and m),
# carried by the target (and by urbantrench.pc), so that find_package users need nothing more.
set(UT_CXX_RUNTIME_LIBS ${CMAKE_CXX_IMPLICIT_LINK_LIBRARIES})
if(CMAKE_C_IMPLICIT_LINK_LIBRARIES)
  list(REMOVE_ITEM UT_CXX_RUNTIME_LIBS ${CMAKE_C_IMPLICIT_LINK_LIBRARIES})
endif()
list(REMOVE_DUPLICATES UT_CXX_RUNTIME_LIBS)
set(UT_CXX_RUNTIME_LIBS "${UT_CXX_RUNTIME_LIBS}" PARENT_SCOPE)
target_link_libraries(urbantrench_sdk INTERFACE ${UT_CXX_RUNTIME_LIBS})
target_compile_definitions(urbantrench_sdk PRIVATE EIGEN_MPL2_ONLY)
ut_project_warnings(urbantrench_sdk)
# urbantrench_core_internal: the SDK's WGS84 geodesy and angle helpers (core/include:
# core/geodesy.hpp, core/angles.hpp) for the tools and tests that need them, without the
# rest of sdk/ on their include path. Header-only as a target: core/geodesy.cpp is compiled
# once, into the SDK, which it links, so that no program links two copies of it.
add_library(urbantrench_core_internal INTERFACE)
target_include_directories(urbantrench_core_internal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/core/include)
target_link_libraries(urbantrench_core_internal INTERFACE urbantrench_sdk Eigen3::Eigen)
target_compile_features(urbantrench_core_internal INTERFACE cxx_std_17)

# urbantrench_map_blob_internal: the SDK's UTB blob writer and header reader (map/include:
# map/map_blob.hpp) for utrench-extract --blob and utrench-map-blob, without the rest of sdk/.
add_library(urbantrench_map_blob_internal INTERFACE)
target_include_directories(urbantrench_map_blob_internal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/map/include)
target_link_libraries(urbantrench_map_blob_internal INTERFACE urbantrench_sdk)
target_compile_features(urbantrench_map_blob_internal INTERFACE cxx_std_17)

# The map reader checks maps against schema/trench_map.sql, embedded at configure time.
include(${PROJECT_SOURCE_DIR}/cmake/EmbedSchema.cmake)
ut_embed_schema(${PROJECT_BINARY_DIR}/generated/map/trench_map_schema.h)
install(TARGETS urbantrench_sdk EXPORT UrbanTrenchTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT sdk LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT sdk)

# UT_BUILD_SHARED: liburbantrench.so.MAJOR from the same objects (whole archive), exporting
# only the ut_* functions (hidden visibility plus a version script), UrbanTrench::sdk_shared.
if(UT_BUILD_SHARED)
  add_library(urbantrench_sdk_shared SHARED ${CMAKE_CURRENT_SOURCE_DIR}/shared_library.c)
  add_library(UrbanTrench::sdk_shared ALIAS urbantrench_sdk_shared)
  set_target_properties(urbantrench_sdk_shared PROPERTIES OUTPUT_NAME urbantrench EXPORT_NAME sdk_shared
    VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR} LINKER_LANGUAGE CXX
    LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/urbantrench.map)
  target_include_directories(urbantrench_sdk_shared
    INTERFACE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  # ut.h's UT_API: dllimport for users of the DLL on Windows (nothing elsewhere).
  target_compile_definitions(urbantrench_sdk_shared INTERFACE UT_SHARED)
  if(WIN32)
    target_compile_definitions(urbantrench_sdk PRIVATE UT_BUILDING_SHARED)
  endif()
  target_link_libraries(urbantrench_sdk_shared PRIVATE "$<LINK_LIBRARY:WHOLE_ARCHIVE,urbantrench_sdk>"
    SQLite::SQLite3)
  target_link_options(urbantrench_sdk_shared PRIVATE
    "LINKER:--version-script=${CMAKE_CURRENT_SOURCE_DIR}/urbantrench.map" "LINKER:--no-undefined")
  install(TARGETS urbantrench_sdk_shared EXPORT UrbanTrenchTargets
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT sdk NAMELINK_COMPONENT sdk)
endif()
