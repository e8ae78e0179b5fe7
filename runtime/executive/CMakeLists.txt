# The firmware's executive core: the supervisor state machine (observation model -> detector ->
# responder or policy -> action), its telemetry and transition rings, and the fixed-rate loop.
# No OS headers: clocks come through hal::Clock (drivers/clock), set-up through drivers/rt.
add_library(erm_executive STATIC supervisor_state.cpp tick_io.cpp supervisor_config.cpp detector_arming.cpp supervisor.cpp
  fixed_rate_loop.cpp)
erm_target_defaults(erm_executive)
target_link_libraries(erm_executive PUBLIC erm_bo erm_detection erm_hal_ports erm_hal_types erm_base)

