add_subdirectory(cli)
add_subdirectory(executive)
add_subdirectory(model_io)
add_subdirectory(tools)
