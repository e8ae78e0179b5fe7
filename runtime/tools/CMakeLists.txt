add_subdirectory(erm_model)
add_subdirectory(erm_ecu)
