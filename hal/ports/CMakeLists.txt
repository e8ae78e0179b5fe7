# Abstract ports (camera, CAN, clock): interfaces only, no OS headers. Drivers implement them.
add_library(erm_hal_ports INTERFACE)
erm_target_defaults(erm_hal_ports)
target_link_libraries(erm_hal_ports INTERFACE erm_base erm_hal_types)
