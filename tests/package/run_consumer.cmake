# Usage: cmake -DBUILD_DIR=... -DCONSUMER_DIR=... -DWORK_DIR=... -DMAKE_MAP=... -DCC=...
#              [-DPKG_CONFIG=pkg-config] [-DLIBDIR=lib] [-DSANITIZE=ON] -P run_consumer.cmake
file(REMOVE_RECURSE "${WORK_DIR}")
set(prefix "${WORK_DIR}/prefix")

function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  message(STATUS "${out}")
endfunction()

run(${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${prefix}" --component sdk)
run(${EMULATOR} "${MAKE_MAP}" "${WORK_DIR}/street.gpkg")
set(flags "")
if(SANITIZE)
  set(flags "-fsanitize=address,undefined")
endif()
# C only: the consumer project enables no C++, so nothing but the package can bring the runtime.
run(${CMAKE_COMMAND} -S "${CONSUMER_DIR}" -B "${WORK_DIR}/build" -G "${GENERATOR}"
    "-DCMAKE_PREFIX_PATH=${prefix}" "-DCMAKE_C_COMPILER=${CC}" "-DCMAKE_C_FLAGS=${flags}"
    "-DCMAKE_EXE_LINKER_FLAGS=${flags}")
run(${CMAKE_COMMAND} --build "${WORK_DIR}/build")
file(READ "${WORK_DIR}/build/CMakeCache.txt" cache)
if(cache MATCHES "CMAKE_CXX_COMPILER:")
  message(FATAL_ERROR "the consumer project enabled C++")
endif()
run(${EMULATOR} "${WORK_DIR}/build/consumer_static" "${WORK_DIR}/street.gpkg")
if(EXISTS "${WORK_DIR}/build/consumer_short_enums")
  run(${EMULATOR} "${WORK_DIR}/build/consumer_short_enums" "${WORK_DIR}/street.gpkg")
endif()
if(EXISTS "${WORK_DIR}/build/consumer_shared")
  run(${EMULATOR} "${WORK_DIR}/build/consumer_shared" "${WORK_DIR}/street.gpkg")
  # It really runs on the installed liburbantrench.so.MAJOR.
  execute_process(COMMAND readelf -d "${WORK_DIR}/build/consumer_shared" OUTPUT_VARIABLE dyn)
  if(NOT dyn MATCHES "NEEDED[^\n]*liburbantrench\\.so\\.[0-9]+\\]")
    message(FATAL_ERROR "consumer_shared does not need liburbantrench.so.MAJOR:\n${dyn}")
  endif()
endif()

# Not CMake: cc $(pkg-config --cflags --libs urbantrench), the installed .pc file found by
# PKG_CONFIG_PATH alone (it is relocatable: the prefix comes from its own place).
if(PKG_CONFIG)
  set(ENV{PKG_CONFIG_PATH} "${prefix}/${LIBDIR}/pkgconfig")
  execute_process(COMMAND ${PKG_CONFIG} --cflags --libs urbantrench RESULT_VARIABLE rc
                  OUTPUT_VARIABLE pc_flags ERROR_VARIABLE pc_err OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "pkg-config urbantrench failed: ${pc_err}")
  endif()
  execute_process(COMMAND ${PKG_CONFIG} --variable=libdir urbantrench OUTPUT_VARIABLE pc_libdir
                  OUTPUT_STRIP_TRAILING_WHITESPACE)
  message(STATUS "pkg-config --cflags --libs urbantrench: ${pc_flags}")
  separate_arguments(pc_list UNIX_COMMAND "${pc_flags}")
  separate_arguments(flag_list UNIX_COMMAND "${flags}")
  run(${CC} -std=c99 ${flag_list} "${CONSUMER_DIR}/main.c" -o "${WORK_DIR}/consumer_pkgconfig" ${pc_list} -lm
      "-Wl,-rpath,${pc_libdir}")
  run(${EMULATOR} "${WORK_DIR}/consumer_pkgconfig" "${WORK_DIR}/street.gpkg")
else()
  message(STATUS "pkg-config not found: the pkg-config build is not tested")
endif()
