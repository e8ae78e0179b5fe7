# Port implementations, one folder and one target per kind: clocks, real-time set-up, the
# in-process loopback CAN bus and SocketCAN (the same hal::CanPort), cameras (frame mailbox,
# shared memory), input files, the candump log of a port.
add_subdirectory(clock)
add_subdirectory(rt)
add_subdirectory(can_loopback)
add_subdirectory(socketcan)
add_subdirectory(can_log)
add_subdirectory(camera)
add_subdirectory(file)
