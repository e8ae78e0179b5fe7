# Contract tests: one suite per port or interface, which every implementation must pass (label
# "contract"). The suites are libraries of clauses, so that a later driver (SocketCAN) or
# responder runs the very same checks.
erm_unit_test(erm_test_responder_contract SOURCES responder_contract.cpp test_responder_contract.cpp
  LIBS erm_experiment erm_sim_plant erm_scenario LABELS contract)
target_compile_definitions(erm_test_responder_contract PRIVATE ERM_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sim/scenarios")
erm_unit_test(erm_test_can_port_contract SOURCES can_port_contract.cpp test_can_port_contract.cpp
  LIBS erm_can_loopback erm_clock_drivers LABELS contract)
# The SocketCAN driver on ERM_VCAN_IFACE (two sockets of one interface); without the variable or
# without CAN in the kernel the socket tests say so (WARN) and only the start-up errors run.
erm_unit_test(erm_test_socketcan_contract SOURCES can_port_contract.cpp test_socketcan_contract.cpp
  LIBS erm_socketcan erm_clock_drivers LABELS contract socketcan)
