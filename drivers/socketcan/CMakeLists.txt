# hal::CanPort on a Linux SocketCAN interface (issue 19): a raw CAN socket on can0, vcan0, ...
# The pure parts (frame and error-frame conversions, the receive-time conversion) are their own
# file so the unit tests run them without a socket; the port needs a kernel with CAN.
add_library(erm_socketcan STATIC socketcan_frames.cpp socketcan_port.cpp)
erm_target_defaults(erm_socketcan)
target_link_libraries(erm_socketcan PUBLIC erm_hal_ports)
