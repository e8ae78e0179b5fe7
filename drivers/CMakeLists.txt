# Port implementations (SocketCAN, loopback CAN, camera sources, clocks) arrive with later issues.
