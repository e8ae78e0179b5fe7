# The worst-case agent: pure-pursuit lane keeping and a PI speed controller; never avoids.
add_library(erm_autopilot STATIC autopilot.cpp)
erm_target_defaults(erm_autopilot)
target_link_libraries(erm_autopilot PUBLIC erm_world erm_vehicle erm_hal_types)
