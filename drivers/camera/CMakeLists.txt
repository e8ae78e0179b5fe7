# hal::CameraSource drivers. For now the in-process frame mailbox (simulator -> firmware);
# shared-memory and file-replay sources come later behind the same port.
add_library(erm_camera_drivers STATIC frame_mailbox.cpp)
erm_target_defaults(erm_camera_drivers)
target_link_libraries(erm_camera_drivers PUBLIC erm_hal_ports)
