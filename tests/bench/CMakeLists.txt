# erm-bench: the timing benchmarks, one subcommand each. Links the allocation counter so that
# benchmarks can report allocations per operation.
add_executable(erm-bench main.cpp report.cpp bench_detect.cpp)
erm_target_defaults(erm-bench)
target_link_libraries(erm-bench PRIVATE erm_cli erm_alloc_counter erm_detection Eigen3::Eigen)

# bench-smoke: each benchmark runs briefly and must produce its JSON (no timing is asserted).
add_test(NAME bench_smoke_detect COMMAND erm-bench detect --samples 200 --json)
set_tests_properties(bench_smoke_detect PROPERTIES LABELS "bench-smoke"
  PASS_REGULAR_EXPRESSION "\"step_us_p50\": [0-9]")
