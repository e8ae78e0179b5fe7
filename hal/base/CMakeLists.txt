# Fixed-capacity containers, the status and value-or-message types, little-endian fields, CRC-32,
# and text made safe for one-line messages: the only code every layer may use.
add_library(erm_base STATIC status.cpp crc32.cpp message_text.cpp)
erm_target_defaults(erm_base)
