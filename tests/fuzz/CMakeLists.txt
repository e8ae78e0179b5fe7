# Every libFuzzer target of tests/fuzz (one per parser of outside data: the .ermq loader, the CAN
# codec, erm-ecu's configuration, JSON, thresholds, safetensors, scenarios, number files, the
# SocketCAN frames, the shared-memory camera, PNG, datasets), each fuzzed briefly in turn
# (label "fuzz"). libFuzzer needs clang whatever compiler builds the rest, so run_all.sh builds
# them itself into <build>/fuzz (ASan + UBSan; only what changed is rebuilt); it fails if clang
# is missing. `run_all.sh REPO OUT SECONDS model_blob` fuzzes one target alone, for a long run of it.
set(ERM_FUZZ_SECONDS_PER_TARGET 10 CACHE STRING "Seconds each libFuzzer target fuzzes for in the fuzz test")
add_test(NAME fuzz_all
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_all.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/fuzz ${ERM_FUZZ_SECONDS_PER_TARGET})
# 12 targets x 10 s of fuzzing; a first build of all of them takes a few minutes more.
set_tests_properties(fuzz_all PROPERTIES LABELS "fuzz" TIMEOUT 1800)
