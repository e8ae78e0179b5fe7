# Fixed-capacity containers and the status type: the only code every layer may use.
add_library(erm_base STATIC status.cpp crc32.cpp)
erm_target_defaults(erm_base)
