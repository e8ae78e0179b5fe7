add_subdirectory(erm_model)
