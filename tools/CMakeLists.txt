# Offline GNSS tools: one folder per job (gnss readers and orbits, replay, simulator, report).
# common/ is added by the top CMakeLists.txt, before extract/, which uses it too;
# evidence-fit/ is a Python script (docs/calibration.md), nothing to build.
add_subdirectory(gnss)
add_subdirectory(predict)
add_subdirectory(replay)
add_subdirectory(report)
add_subdirectory(sim)
