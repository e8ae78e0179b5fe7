# The firmware node (erm_ecu): the supervisor wired to its camera and CAN ports through the
# message codec, and the configuration table of erm-ecu.
add_library(erm_ecu STATIC ecu.cpp ecu_config.cpp startup.cpp)
erm_target_defaults(erm_ecu)
target_link_libraries(erm_ecu PUBLIC erm_executive erm_codec erm_bo erm_hal_ports erm_hal_types PRIVATE erm_file_driver erm_rt_setup)

# The lockstep handshake with a simulated vehicle in another process (erm-ecu --lockstep).
add_library(erm_ecu_lockstep STATIC lockstep.cpp)
erm_target_defaults(erm_ecu_lockstep)
target_link_libraries(erm_ecu_lockstep PUBLIC erm_hal_ports erm_hal_types erm_clock_drivers erm_base PRIVATE erm_codec)

# The model the firmware loads at start-up (the int8 VAE): a target of its own, so the node
# itself links no VAE.
add_library(erm_ecu_model STATIC observation_loader.cpp)
erm_target_defaults(erm_ecu_model)
target_link_libraries(erm_ecu_model PUBLIC erm_executive erm_base PRIVATE erm_int8 erm_int8_file)
