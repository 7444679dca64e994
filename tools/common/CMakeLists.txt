# urbantrench_safeio: safe outputs for the command-line tools (extractor, replay, reports):
# refuses devices/FIFOs/folders as output files, atomic files and folders, signal cleanup.
# C++17 and POSIX only, so every tool can link it whatever else is built.
add_library(urbantrench_safeio STATIC src/safe_output.cpp)
target_include_directories(urbantrench_safeio PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# The registry of outputs to remove on a signal is guarded by a mutex.
target_link_libraries(urbantrench_safeio PUBLIC Threads::Threads)
target_compile_features(urbantrench_safeio PUBLIC cxx_std_17)
ut_project_warnings(urbantrench_safeio)
