# Tests that need a real CAN interface (label "hil"): natively where ERM_VCAN_IFACE names a vcan,
# else in the HIL VM (toolchain/hil/vm.sh); ERM_HIL_VM=0 skips them (CTest: skipped).
add_test(NAME hil_two_process COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/two_process.sh $<TARGET_FILE_DIR:erm-ecu> ${PROJECT_SOURCE_DIR})
set_tests_properties(hil_two_process PROPERTIES LABELS "hil" SKIP_RETURN_CODE 77 RESOURCE_LOCK hil_vm)
add_test(NAME hil_socketcan_contract COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/socketcan_contract.sh
  $<TARGET_FILE:erm_test_socketcan_contract> ${PROJECT_SOURCE_DIR})
set_tests_properties(hil_socketcan_contract PROPERTIES LABELS "hil" SKIP_RETURN_CODE 77 RESOURCE_LOCK hil_vm)
add_test(NAME hil_faults COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/faults.sh $<TARGET_FILE_DIR:erm-ecu> ${PROJECT_SOURCE_DIR})
set_tests_properties(hil_faults PROPERTIES LABELS "hil" SKIP_RETURN_CODE 77 RESOURCE_LOCK hil_vm)
add_test(NAME hil_silence COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/silence.sh $<TARGET_FILE_DIR:erm-ecu> ${PROJECT_SOURCE_DIR})
set_tests_properties(hil_silence PROPERTIES LABELS "hil" SKIP_RETURN_CODE 77 RESOURCE_LOCK hil_vm TIMEOUT 2700)
add_test(NAME hil_robustness COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/robustness.sh $<TARGET_FILE_DIR:erm-ecu> ${PROJECT_SOURCE_DIR})
set_tests_properties(hil_robustness PROPERTIES LABELS "hil" SKIP_RETURN_CODE 77 RESOURCE_LOCK hil_vm)
