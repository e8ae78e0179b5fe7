# The bus read by outside tools (label "integration"): candump logs decoded with erm.dbc through
# python3-canmatrix and python3-can, against the run's telemetry.
add_test(NAME bus_log_canmatrix COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_bus_log.sh $<TARGET_FILE_DIR:erm-sim> ${PROJECT_SOURCE_DIR})
set_tests_properties(bus_log_canmatrix PROPERTIES LABELS "integration")
