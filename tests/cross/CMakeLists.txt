# The aarch64 int8 kernels, cross-compiled and run under qemu-user (label "cross"; the ECU's
# CPU). Slow to compile (~1.5 min on one core the first time); objects are kept in the build tree.
add_test(NAME cross_aarch64_int8 COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_aarch64_int8.sh ${PROJECT_SOURCE_DIR}
  ${PROJECT_BINARY_DIR})
set_tests_properties(cross_aarch64_int8 PROPERTIES LABELS "cross" TIMEOUT 600)
