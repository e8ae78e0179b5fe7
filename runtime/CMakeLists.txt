# The firmware: the executive, the node and its messages, the model as the target loads it, and
# the erm-ecu binary.
add_subdirectory(codec)
add_subdirectory(executive)
add_subdirectory(model_io)
add_subdirectory(ecu)
add_subdirectory(erm_ecu)
# The host's plumbing and tools (erm-model): sim/ and the tools depend on it, the firmware never.
add_subdirectory(host)
