# erm-ecu: the firmware binary -- configuration, model, real-time set-up, the firmware node on
# its ports. Links firmware targets only (checked: toolchain/cmake/ErmFirmwareCheck.cmake).
add_executable(erm-ecu main.cpp)
erm_target_defaults(erm-ecu)
target_link_libraries(erm-ecu PRIVATE erm_ecu erm_ecu_model erm_ecu_lockstep erm_can_loopback erm_camera_drivers erm_shm_camera erm_socketcan erm_can_log erm_clock_drivers)
