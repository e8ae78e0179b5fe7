# Input files read at start-up (configuration, models): checked, capped, errors as values.
add_library(erm_file_driver STATIC input_file.cpp)
erm_target_defaults(erm_file_driver)
target_link_libraries(erm_file_driver PUBLIC erm_base)
