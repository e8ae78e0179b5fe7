# hal::CameraSource drivers: the in-process frame mailbox (simulator -> firmware) and the
# shared-memory channel below; a file-replay source comes later behind the same port.
add_library(erm_camera_drivers STATIC frame_mailbox.cpp)
erm_target_defaults(erm_camera_drivers)
target_link_libraries(erm_camera_drivers PUBLIC erm_hal_ports)

# The camera between processes (issue 19): a POSIX shared-memory frame channel, one writer
# (ShmFrameWriter, the simulator's side) and any readers (ShmFrameReader, a hal::CameraSource).
add_library(erm_shm_camera STATIC shm_frame_channel.cpp bus_error_guard.cpp)
erm_target_defaults(erm_shm_camera)
target_link_libraries(erm_shm_camera PUBLIC erm_hal_ports)
