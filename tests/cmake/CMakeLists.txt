# The build's own rules, checked on fixtures (label "unit": quick, no build of the product).
add_test(NAME cmake_firmware_check COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_firmware_check.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(cmake_firmware_check PROPERTIES LABELS "unit")
