# Port implementations, one folder and one target per kind. SocketCAN, loopback CAN and camera
# sources arrive with later issues.
add_subdirectory(clock)
add_subdirectory(rt)
