# Response generation: error-rate filters, the age penalty and exploration schedule, the UCB
# acquisition and its maximiser, the GP-UCB responder and the paper's baselines, and the
# registry of responders by name.
add_library(erm_bo STATIC
  error_rate.cpp schedules.cpp acquisition.cpp acquisition_maximiser.cpp
  gp_ucb_responder.cpp baseline_responders.cpp responder_registry.cpp)
erm_target_defaults(erm_bo)
target_link_libraries(erm_bo PUBLIC erm_gp erm_detection erm_hal_types)
# As in erm_gp: the candidate loops vectorise only without trapping-math semantics.
target_compile_options(erm_bo PRIVATE -fno-math-errno -fno-trapping-math)
