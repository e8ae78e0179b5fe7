# The bus recorded in candump's log format (--log on erm-ecu and erm-sim): a hal::CanPort that
# passes everything through and queues each frame for a writer thread.
add_library(erm_can_log STATIC candump_log.cpp)
erm_target_defaults(erm_can_log)
target_link_libraries(erm_can_log PUBLIC erm_hal_ports erm_hal_types erm_base)
find_package(Threads REQUIRED)
target_link_libraries(erm_can_log PRIVATE Threads::Threads)
