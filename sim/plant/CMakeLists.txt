# The simulated vehicle behind a CAN node (policy ECU, test bench, camera, actuators) for the
# firmware node in lockstep, and the per-replication set-up every closed-loop run shares.
add_library(erm_sim_plant STATIC scenario_world.cpp vehicle_plant.cpp)
erm_target_defaults(erm_sim_plant)
target_link_libraries(erm_sim_plant PUBLIC erm_simulator erm_autopilot erm_scenario erm_episode erm_world erm_codec erm_hal_ports)
