# The build's own rules, checked on fixtures (label "unit": quick, no build of the product).
add_test(NAME cmake_firmware_check COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_firmware_check.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(cmake_firmware_check PROPERTIES LABELS "unit")

# The firmware image's compile commands (toolchain/cmake/ErmFirmwareImage.cmake): every one without
# exceptions and RTTI and with the frame bound, and those flags refuse a file that throws.
add_test(NAME cmake_firmware_flags COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_firmware_flags.py
  ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/firmware_flags)
set_tests_properties(cmake_firmware_flags PROPERTIES LABELS "unit;firmware")
