add_subdirectory(erm_sim)
