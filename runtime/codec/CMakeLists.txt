# The CAN messages between erm and the vehicle: encoders, strict decoders, the CRC-8 and the
# alive-counter check that protect them, and erm.dbc, the same layouts for standard CAN tools.
add_library(erm_codec STATIC crc8.cpp messages.cpp alive_counter.cpp)
erm_target_defaults(erm_codec)
target_link_libraries(erm_codec PUBLIC erm_hal_types erm_base)
