# An outside C-only project finds the installed SDK with find_package(UrbanTrench), links
# UrbanTrench::sdk (static) and UrbanTrench::sdk_shared, and the same main.c is built with a
# plain `cc $(pkg-config --cflags --libs urbantrench)`: each opens a map, creates a solver and
# solves an epoch. The map is written by ut_package_make_map (the tests' GeoPackage writer).
add_executable(ut_package_make_map make_map.cpp)
target_link_libraries(ut_package_make_map PRIVATE SQLite::SQLite3)
target_include_directories(ut_package_make_map PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(ut_package_make_map PRIVATE UT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_features(ut_package_make_map PRIVATE cxx_std_17)
ut_project_warnings(ut_package_make_map)
find_program(UT_PKG_CONFIG NAMES pkg-config pkgconf)
add_test(NAME package.find_package_consumer
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${PROJECT_BINARY_DIR}
    -DCONSUMER_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer-work
    -DMAKE_MAP=$<TARGET_FILE:ut_package_make_map>
    -DSANITIZE=${UT_SANITIZE}
    -DGENERATOR=${CMAKE_GENERATOR}
    -DCC=${CMAKE_C_COMPILER}
    -DPKG_CONFIG=${UT_PKG_CONFIG}
    -DLIBDIR=${CMAKE_INSTALL_LIBDIR}
    "-DEMULATOR=${CMAKE_CROSSCOMPILING_EMULATOR}"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake)
set_tests_properties(package.find_package_consumer PROPERTIES TIMEOUT 600)
