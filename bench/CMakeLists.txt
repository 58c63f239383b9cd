# Programs that measure and print figures; never part of ctest's pass/fail.
add_subdirectory(accuracy)
add_subdirectory(perf)
add_subdirectory(kernels)
add_subdirectory(protocol)
add_subdirectory(haptics)
add_subdirectory(visual)
