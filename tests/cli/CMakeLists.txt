# Host tools end to end (label "integration").
add_test(NAME cli_erm_model COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_erm_model.sh $<TARGET_FILE_DIR:erm-model>)
set_tests_properties(cli_erm_model PROPERTIES LABELS "integration")
add_test(NAME cli_erm_sim COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_erm_sim.sh $<TARGET_FILE_DIR:erm-sim>
  ${PROJECT_SOURCE_DIR}/sim/scenarios)
set_tests_properties(cli_erm_sim PROPERTIES LABELS "integration")
add_test(NAME cli_erm_model_vae COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_erm_model_vae.sh $<TARGET_FILE_DIR:erm-model>
  $<TARGET_FILE_DIR:erm-sim> ${PROJECT_SOURCE_DIR}/sim/scenarios)
set_tests_properties(cli_erm_model_vae PROPERTIES LABELS "integration")
add_test(NAME cli_erm_ecu COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_erm_ecu.sh $<TARGET_FILE_DIR:erm-ecu> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli_erm_ecu PROPERTIES LABELS "integration")
add_test(NAME cli_erm_sim_ecu COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_erm_sim_ecu.sh $<TARGET_FILE_DIR:erm-sim> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli_erm_sim_ecu PROPERTIES LABELS "integration")
