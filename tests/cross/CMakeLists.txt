# The aarch64 tree's own tests (preset aarch64; label "firmware" with the unit suite, all under
# qemu-aarch64). The host tree runs none of them: make test runs this tree after it.
if(NOT CMAKE_CROSSCOMPILING)
  return()
endif()

# The int8 kernels' second NEON path: the suite runs on a Cortex-A53 (no dot-product
# instructions); the same test again on qemu's "max" CPU takes the +dotprod kernels, so both are
# proved bit-exact against the scalar reference.
set(emulator_max ${CMAKE_CROSSCOMPILING_EMULATOR})
list(TRANSFORM emulator_max REPLACE "^cortex-a53$" "max")
add_test(NAME erm_test_int8_dotprod COMMAND ${emulator_max} $<TARGET_FILE:erm_test_int8>)
set_tests_properties(erm_test_int8_dotprod PROPERTIES LABELS "unit;firmware")

# The closed loop of scenario 1 in lockstep (erm-sim ecu: the firmware node and the simulated
# vehicle): the aarch64 build against the host's (ERM_HOST_BIN_DIR, make test builds it first),
# every tick's telemetry and the outcome compared.
set(ERM_HOST_BIN_DIR "${PROJECT_SOURCE_DIR}/build/release/bin" CACHE PATH "The host tree's products (erm-sim)")
add_test(NAME cross_closed_loop_scenario1
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/compare_closed_loop.sh ${ERM_HOST_BIN_DIR}/erm-sim ${CMAKE_CURRENT_BINARY_DIR}/closed_loop
    ${CMAKE_CROSSCOMPILING_EMULATOR} $<TARGET_FILE:erm-sim>
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(cross_closed_loop_scenario1 PROPERTIES LABELS "firmware;integration" SKIP_RETURN_CODE 77)

# The qemu instruction-count plugin behind make ecu's cost per tick: deterministic, one count a tick.
add_test(NAME cross_instruction_count
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/instruction_count.sh ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/instructions
    ${CMAKE_CROSSCOMPILING_EMULATOR} $<TARGET_FILE:erm-bench>)
set_tests_properties(cross_instruction_count PROPERTIES LABELS "firmware;bench-smoke")
