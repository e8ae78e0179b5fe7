# Host side only: writes the supervisor's telemetry and transition rings as CSV and JSON.
add_library(erm_telemetry_io STATIC telemetry_writer.cpp)
erm_target_defaults(erm_telemetry_io)
target_link_libraries(erm_telemetry_io PUBLIC erm_executive erm_cli)
