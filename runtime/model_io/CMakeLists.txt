# The int8 model blob (.ermq) read from disk at the firmware's start-up.
add_library(erm_int8_file STATIC int8_file.cpp)
erm_target_defaults(erm_int8_file)
target_link_libraries(erm_int8_file PUBLIC erm_int8 erm_base PRIVATE erm_file_driver)
