# erm-bench: the timing benchmarks, one subcommand each. Links the allocation counter so that
# benchmarks can report allocations per operation.
find_package(Threads REQUIRED)
add_executable(erm-bench main.cpp report.cpp bench_detect.cpp bench_bo.cpp bench_sim.cpp bench_vae.cpp bench_tick.cpp)
erm_target_defaults(erm-bench)
# The VAE baseline GEMM must use the same SIMD as the VAE it is compared with.
erm_host_simd(erm-bench)
target_link_libraries(erm-bench PRIVATE erm_cli erm_alloc_counter erm_detection erm_bo erm_acquisition_reference erm_episode erm_render erm_vae erm_int8 erm_int8_quantizer erm_executive erm_ecu
  erm_can_loopback erm_camera_drivers erm_clock_drivers erm_codec Eigen3::Eigen Threads::Threads)

# bench-smoke: each benchmark runs briefly and must produce its JSON (no timing is asserted).
add_test(NAME bench_smoke_detect COMMAND erm-bench detect --samples 200 --json)
set_tests_properties(bench_smoke_detect PROPERTIES LABELS "bench-smoke"
  PASS_REGULAR_EXPRESSION "\"step_us_p50\": [0-9]")
add_test(NAME bench_smoke_bo COMMAND erm-bench bo --responses 5 --warmup 1 --check 2 --json)
set_tests_properties(bench_smoke_bo PROPERTIES LABELS "bench-smoke"
  PASS_REGULAR_EXPRESSION "\"step_us_p50\": [0-9]")
add_test(NAME bench_smoke_sim COMMAND erm-bench sim --ticks 50 --json)
set_tests_properties(bench_smoke_sim PROPERTIES LABELS "bench-smoke"
  PASS_REGULAR_EXPRESSION "\"render_ms_p50\": [0-9]")
add_test(NAME bench_smoke_vae COMMAND erm-bench vae --samples 5 --warmup 1 --json)
set_tests_properties(bench_smoke_vae PROPERTIES LABELS "bench-smoke"
  PASS_REGULAR_EXPRESSION "\"float_ms_p50\": [0-9]")
add_test(NAME bench_smoke_train COMMAND erm-bench train --batches 1 --batch 8 --json)
set_tests_properties(bench_smoke_train PROPERTIES LABELS "bench-smoke"
  PASS_REGULAR_EXPRESSION "\"images_per_s\": [0-9]")
add_test(NAME bench_smoke_tick COMMAND erm-bench tick --responses 3 --json)
set_tests_properties(bench_smoke_tick PROPERTIES LABELS "bench-smoke"
  PASS_REGULAR_EXPRESSION "\"tick_ms_p99\": [0-9]")
