# hal::Clock drivers: the POSIX monotonic clock (real time) and the simulated clock (lockstep).
add_library(erm_clock_drivers STATIC posix_clock.cpp simulated_clock.cpp)
erm_target_defaults(erm_clock_drivers)
target_link_libraries(erm_clock_drivers PUBLIC erm_hal_ports)
