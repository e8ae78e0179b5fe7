add_subdirectory(base)
add_subdirectory(types)
add_subdirectory(ports)
