# hal::CanPort in process: a two-node loopback bus for lockstep simulation and tests. The
# SocketCAN driver implements the same port for buses between processes.
add_library(erm_can_loopback STATIC loopback_can_bus.cpp)
erm_target_defaults(erm_can_loopback)
target_link_libraries(erm_can_loopback PUBLIC erm_hal_ports)
