# erm-ecu: the firmware binary -- configuration, model, real-time set-up, the 20 Hz loop of the
# firmware node on its ports. In-process ports (the simulated vehicle on a loopback CAN bus);
# SocketCAN is another port implementation chosen here, not in the node.
add_executable(erm-ecu main.cpp)
erm_target_defaults(erm-ecu)
target_link_libraries(erm-ecu PRIVATE erm_ecu erm_observation_loader erm_sim_plant erm_experiment erm_can_loopback
  erm_camera_drivers erm_clock_drivers erm_rt_setup erm_telemetry_io erm_cli)
