# Host tools end to end (label "integration").
add_test(NAME cli_erm_model COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_erm_model.sh $<TARGET_FILE_DIR:erm-model>)
set_tests_properties(cli_erm_model PROPERTIES LABELS "integration")
