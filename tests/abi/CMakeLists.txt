# The ABI of ut.h: struct sizes with and without -fshort-enums against the header's table,
# the shared library's exports and SONAME, struct_size and reserved fields, the version check,
# and the stack and heap figures ut.h documents.

# sizes.c twice: the struct layout must not depend on the enum size.
foreach(variant default short_enums)
  add_executable(ut_abi_sizes_${variant} sizes.c)
  target_include_directories(ut_abi_sizes_${variant} PRIVATE ${PROJECT_SOURCE_DIR}/include)
  set_target_properties(ut_abi_sizes_${variant} PROPERTIES C_STANDARD 99 C_EXTENSIONS OFF)
  ut_project_warnings(ut_abi_sizes_${variant})
endforeach()
target_compile_options(ut_abi_sizes_short_enums PRIVATE -fshort-enums)
add_test(NAME abi.struct_sizes_short_enums_and_documented
  COMMAND ${CMAKE_COMMAND} -DDEFAULT_EXE=$<TARGET_FILE:ut_abi_sizes_default>
    -DSHORT_EXE=$<TARGET_FILE:ut_abi_sizes_short_enums> -DHEADER=${PROJECT_SOURCE_DIR}/include/urbantrench/ut.h
    -DSIZEOF_VOID_P=${CMAKE_SIZEOF_VOID_P} "-DEMULATOR=${CMAKE_CROSSCOMPILING_EMULATOR}"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/check_sizes.cmake)

if(TARGET urbantrench_sdk_shared)
  add_test(NAME abi.shared_library_exports_exactly_ut_h
    COMMAND ${CMAKE_COMMAND} -DLIBRARY=$<TARGET_FILE:urbantrench_sdk_shared>
      -DHEADER=${PROJECT_SOURCE_DIR}/include/urbantrench/ut.h -DNM=${CMAKE_NM} -DREADELF=${CMAKE_READELF}
      -DSOVERSION=${PROJECT_VERSION_MAJOR} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_exports.cmake)
endif()

ut_add_gtest(ut_abi_test abi_test.cpp LIBS Eigen3::Eigen)

# Stack and heap: measured on an SDK built without the sanitizers (their redzones and
# interceptors would be measured too), so a sanitizer build compiles its own plain copy.
if(UT_SANITIZE)
  include(${PROJECT_SOURCE_DIR}/sdk/sources.cmake)
  add_library(ut_abi_sdk_plain STATIC ${UT_SDK_SOURCES})
  set_target_properties(ut_abi_sdk_plain PROPERTIES COMPILE_OPTIONS "" LINK_OPTIONS ""
    CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  target_include_directories(ut_abi_sdk_plain PUBLIC ${PROJECT_SOURCE_DIR}/include
    PRIVATE ${UT_SDK_PRIVATE_INCLUDE_DIRS} ${PROJECT_BINARY_DIR}/generated)
  target_link_libraries(ut_abi_sdk_plain PRIVATE Eigen3::Eigen SQLite::SQLite3)
  target_compile_definitions(ut_abi_sdk_plain PRIVATE EIGEN_MPL2_ONLY)
  target_compile_features(ut_abi_sdk_plain PRIVATE cxx_std_17)
  add_dependencies(ut_abi_sdk_plain urbantrench_sdk)  # the generated schema header
  set(ut_abi_sdk ut_abi_sdk_plain)
else()
  set(ut_abi_sdk urbantrench_sdk)
endif()
add_executable(ut_abi_resources resources_test.cpp)
if(UT_SANITIZE)
  set_target_properties(ut_abi_resources PROPERTIES COMPILE_OPTIONS "" LINK_OPTIONS "")
endif()
target_link_libraries(ut_abi_resources PRIVATE ${ut_abi_sdk} SQLite::SQLite3 Eigen3::Eigen Threads::Threads)
target_include_directories(ut_abi_resources PRIVATE ${PROJECT_SOURCE_DIR}/tests ${PROJECT_SOURCE_DIR}/include)
target_compile_definitions(ut_abi_resources PRIVATE UT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  $<$<CONFIG:RelWithDebInfo>:UT_STACK_FIGURE_BUILD>)
target_compile_features(ut_abi_resources PRIVATE cxx_std_17)
ut_project_warnings(ut_abi_resources)
add_test(NAME abi.stack_and_heap_as_documented COMMAND ut_abi_resources ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(abi.stack_and_heap_as_documented PROPERTIES TIMEOUT 600)
