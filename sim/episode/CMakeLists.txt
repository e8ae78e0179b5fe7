# Closed-loop runs: obstacle placement, collisions and road events, outcomes and time series.
add_library(erm_episode STATIC lane_distance.cpp scenario_setup.cpp episode.cpp run.cpp)
erm_target_defaults(erm_episode)
target_link_libraries(erm_episode PUBLIC erm_autopilot erm_world erm_vehicle erm_scenario erm_hal_types erm_base)
