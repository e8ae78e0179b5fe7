add_subdirectory(detection)
add_subdirectory(calibration)
add_subdirectory(gp)
add_subdirectory(bo)
