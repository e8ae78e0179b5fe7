# erm-ecu: the firmware binary -- configuration, model, real-time set-up, the firmware node on
# its ports. Links firmware targets only (checked: toolchain/cmake/ErmFirmwareCheck.cmake).
add_executable(erm-ecu main.cpp)
erm_target_defaults(erm-ecu)
target_link_libraries(erm-ecu PRIVATE erm_ecu erm_ecu_model erm_rt_setup erm_ecu_lockstep erm_can_loopback erm_camera_drivers erm_shm_camera erm_socketcan erm_can_log erm_clock_drivers)
if(CMAKE_CROSSCOMPILING)
  # The ECU's artefact is one self-contained file: the C and C++ runtimes linked in, nothing to
  # install beside it (make ecu; its footprint is docs/ecu.md's flash figure).
  target_link_options(erm-ecu PRIVATE -static)
endif()
