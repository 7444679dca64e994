cmake_minimum_required(VERSION 3.16)
# C++17 is asked for by each target (target_compile_features) and extensions are off, so
# the compilers get -std=c++17, not their default gnu++17: with CMP0128 NEW the standard
# flag is added whenever the extensions setting differs from the compiler's default, even
# where the default standard already satisfies cxx_std_17.
if(POLICY CMP0128)
  cmake_policy(SET CMP0128 NEW)
endif()
# The version is the public header's (UT_VERSION_MAJOR/MINOR/PATCH), so that the library's
# SONAME, the package version and ut_version_number() cannot disagree.
file(STRINGS "${CMAKE_CURRENT_SOURCE_DIR}/include/urbantrench/ut.h" ut_version_lines
     REGEX "^#define UT_VERSION_(MAJOR|MINOR|PATCH) +[0-9]+")
foreach(part MAJOR MINOR PATCH)
  string(REGEX MATCH "UT_VERSION_${part} +([0-9]+)" _ "${ut_version_lines}")
  set(ut_version_${part} "${CMAKE_MATCH_1}")
endforeach()
project(UrbanTrench VERSION ${ut_version_MAJOR}.${ut_version_MINOR}.${ut_version_PATCH} LANGUAGES C CXX)

set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_C_STANDARD 99)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(UT_BUILD_EXTRACT "Build the trench-map extractor (needs GDAL and Boost)" ON)
option(UT_BUILD_TOOLS "Build the offline GNSS tools: RINEX, replay, simulator, reports (needs Cairo)" ON)
option(UT_BUILD_EXAMPLES "Build the integration examples" ON)
option(UT_BUILD_TESTS "Build the tests" ON)
option(UT_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(UT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(UT_WERROR "Treat warnings in project code as errors" OFF)
option(UT_BUILD_SHARED "Also build the SDK as a shared library (liburbantrench.so.MAJOR, UrbanTrench::sdk_shared)" ON)

include(GNUInstallDirs)
include(cmake/UtWarnings.cmake)

if(UT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(SQLite3 REQUIRED)
find_package(Threads REQUIRED)

# Where the real sample data lives; tests skip with a message where it is absent.
set(UT_DATA_DIR "$ENV{UT_DATA_DIR}" CACHE PATH "Real sample data (default: ../shared/data beside the checkout)")
if(NOT UT_DATA_DIR)
  get_filename_component(UT_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)
endif()

add_subdirectory(sdk)
# Safe outputs (no GDAL, no SDK), shared by the extractor and the offline tools.
if((UT_BUILD_EXTRACT AND EXISTS "${PROJECT_SOURCE_DIR}/extract/CMakeLists.txt") OR
   (UT_BUILD_TOOLS AND EXISTS "${PROJECT_SOURCE_DIR}/tools/CMakeLists.txt"))
  add_subdirectory(tools/common)
endif()
if(UT_BUILD_EXTRACT AND EXISTS "${PROJECT_SOURCE_DIR}/extract/CMakeLists.txt")
  add_subdirectory(extract)
endif()
if(UT_BUILD_TOOLS AND EXISTS "${PROJECT_SOURCE_DIR}/tools/CMakeLists.txt")
  add_subdirectory(tools)
endif()
if(UT_BUILD_EXAMPLES AND EXISTS "${PROJECT_SOURCE_DIR}/examples/CMakeLists.txt")
  add_subdirectory(examples)
endif()
if(UT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(UT_BUILD_BENCHMARKS AND EXISTS "${PROJECT_SOURCE_DIR}/bench/CMakeLists.txt")
  add_subdirectory(bench)
endif()

# Package config: find_package(UrbanTrench) -> UrbanTrench::sdk
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/UrbanTrenchConfig.cmake.in
  "${PROJECT_BINARY_DIR}/UrbanTrenchConfig.cmake"
  INSTALL_DESTINATION "${CMAKE_INSTALL_LIBDIR}/cmake/UrbanTrench")
write_basic_package_version_file("${PROJECT_BINARY_DIR}/UrbanTrenchConfigVersion.cmake"
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES "${PROJECT_BINARY_DIR}/UrbanTrenchConfig.cmake"
              "${PROJECT_BINARY_DIR}/UrbanTrenchConfigVersion.cmake"
        DESTINATION "${CMAKE_INSTALL_LIBDIR}/cmake/UrbanTrench" COMPONENT sdk)
# The SDK's export set holds only the SDK; other parts (extract) export their own
# sets, which the package config includes when they are installed.
install(EXPORT UrbanTrenchTargets NAMESPACE UrbanTrench::
        DESTINATION "${CMAKE_INSTALL_LIBDIR}/cmake/UrbanTrench" COMPONENT sdk)
# pkg-config for builds that are not CMake: Libs has the shared library when it is built,
# Libs.private (pkg-config --static) what the static archive needs, the C++ runtime included.
set(UT_PC_PRIVATE_LIBS "-lsqlite3")
foreach(lib ${UT_CXX_RUNTIME_LIBS})
  string(APPEND UT_PC_PRIVATE_LIBS " -l${lib}")
endforeach()
if(UT_BUILD_SHARED)
  set(UT_PC_LIBS "")
else()
  set(UT_PC_LIBS " ${UT_PC_PRIVATE_LIBS}")
endif()
file(RELATIVE_PATH UT_PC_PREFIX_FROM_PCDIR "/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/")
string(REGEX REPLACE "/$" "" UT_PC_PREFIX_FROM_PCDIR "${UT_PC_PREFIX_FROM_PCDIR}")
configure_file(cmake/urbantrench.pc.in "${PROJECT_BINARY_DIR}/urbantrench.pc" @ONLY)
install(FILES "${PROJECT_BINARY_DIR}/urbantrench.pc" DESTINATION "${CMAKE_INSTALL_LIBDIR}/pkgconfig" COMPONENT sdk)
install(DIRECTORY include/urbantrench DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}" COMPONENT sdk)
install(DIRECTORY schema/ DESTINATION "${CMAKE_INSTALL_DATADIR}/urbantrench/schema" COMPONENT sdk)
