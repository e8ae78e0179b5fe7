# Host-side plumbing and tools: never linked into the firmware (toolchain/cmake/ErmFirmwareCheck.cmake).
add_subdirectory(cli)
add_subdirectory(model_io)
add_subdirectory(telemetry_io)
add_subdirectory(erm_model)
