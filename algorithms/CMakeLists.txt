add_subdirectory(detection)
