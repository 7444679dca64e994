# A firmware-style consumer: C only, no C++ toolchain enabled. The package must carry
# whatever the SDK needs beyond C (the C++ runtime of the static archive).
cmake_minimum_required(VERSION 3.16)
project(app LANGUAGES C)
find_package(UrbanTrench 0.1 REQUIRED)
# The static library (UrbanTrench::sdk) and, when installed, the shared one.
add_executable(consumer_static main.c)
target_link_libraries(consumer_static PRIVATE UrbanTrench::sdk m)
if(TARGET UrbanTrench::sdk_shared)
  add_executable(consumer_shared main.c)
  target_link_libraries(consumer_shared PRIVATE UrbanTrench::sdk_shared m)
endif()
set_target_properties(consumer_static PROPERTIES C_STANDARD 99 C_EXTENSIONS OFF)
# The same program with 1-byte enums against the library built with int-sized ones: the
# layouts must agree (ut.h "Binary compatibility"), so it must give the same answers.
if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
  add_executable(consumer_short_enums main.c)
  target_compile_options(consumer_short_enums PRIVATE -fshort-enums)
  target_link_libraries(consumer_short_enums PRIVATE UrbanTrench::sdk m)
endif()
