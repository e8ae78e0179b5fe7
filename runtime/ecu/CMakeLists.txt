# The firmware node (erm_ecu): the supervisor wired to its camera and CAN ports through the
# message codec, and the configuration table of erm-ecu. The model loader (start-up only) is a
# target of its own, so the node links neither VAE.
add_library(erm_ecu STATIC ecu.cpp ecu_config.cpp)
erm_target_defaults(erm_ecu)
target_link_libraries(erm_ecu PUBLIC erm_executive erm_codec erm_bo erm_hal_ports erm_hal_types)

add_library(erm_observation_loader STATIC observation_loader.cpp)
erm_target_defaults(erm_observation_loader)
target_link_libraries(erm_observation_loader PUBLIC erm_executive PRIVATE erm_vae erm_int8 erm_vae_file erm_int8_file)
