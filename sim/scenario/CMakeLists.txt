# The scenario data files' loader and validator, and the seeded per-run draw (host-side: it
# allocates and throws, so it sits with the tools, not on the tick path).
add_library(erm_scenario STATIC scenario_loader.cpp scenario_draw.cpp)
erm_target_defaults(erm_scenario)
target_link_libraries(erm_scenario PUBLIC erm_cli erm_sim_geometry erm_world erm_base)
