# erm-sim: the simulator's host tool (render, contact-sheet, scenario, plot, dataset, error-profile, experiment, ecu, serve).
add_executable(erm-sim main.cpp approach.cpp render_command.cpp contact_sheet_command.cpp scenario_command.cpp
  dataset_command.cpp plot_command.cpp scenario_run.cpp error_profile_command.cpp
  experiment_command.cpp detector_study_command.cpp ecu_command.cpp serve_command.cpp)
erm_target_defaults(erm-sim)
target_link_libraries(erm-sim PRIVATE erm_calibration erm_cli erm_episode erm_simulator erm_render erm_scenario erm_world erm_dataset erm_base erm_vae erm_vae_file erm_int8 erm_int8_file erm_detection erm_experiment erm_observation_loader
  erm_ecu erm_sim_plant erm_can_loopback erm_camera_drivers erm_shm_camera erm_socketcan erm_can_log erm_clock_drivers erm_telemetry_io)
