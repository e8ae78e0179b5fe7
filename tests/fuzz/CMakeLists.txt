# The .ermq loader's libFuzzer target, run briefly (label "fuzz"). libFuzzer needs clang
# whatever compiler builds the rest, so run_fuzz.sh builds it; it fails if clang is missing.
set(ERM_FUZZ_SECONDS 30 CACHE STRING "Seconds the fuzz test fuzzes for")
add_test(NAME fuzz_model_blob
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/fuzz ${ERM_FUZZ_SECONDS})
set_tests_properties(fuzz_model_blob PROPERTIES LABELS "fuzz" TIMEOUT 600)
