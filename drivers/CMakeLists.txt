# Port implementations, one folder and one target per kind. SocketCAN arrives with a later
# issue, behind the same hal::CanPort as the loopback bus.
add_subdirectory(clock)
add_subdirectory(rt)
add_subdirectory(can_loopback)
add_subdirectory(camera)
add_subdirectory(file)
