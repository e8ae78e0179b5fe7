# The paper's experiment campaign (METHOD.md section 7): closed-loop runs of the nine scenarios
# with the VAE, the detector and a responder; the heuristic baselines; Table 1 and its figures.
find_package(Threads REQUIRED)
add_library(erm_experiment STATIC closed_loop.cpp swerve_responder.cpp responder_registry.cpp campaign.cpp report.cpp false_alarms.cpp objective_map.cpp
                                   top_down_plot.cpp thresholds.cpp drive_series.cpp detector_replay.cpp detector_study.cpp)
erm_target_defaults(erm_experiment)
target_link_libraries(erm_experiment PUBLIC erm_executive erm_sim_plant erm_simulator erm_episode erm_scenario erm_bo erm_detection erm_autopilot PRIVATE erm_observation_loader erm_calibration erm_cli Threads::Threads)
