# erm-model: host tool that prepares what the firmware loads (the VAE, thresholds).
add_executable(erm-model main.cpp calibrate_command.cpp detect_command.cpp sample_command.cpp parameter_list.cpp
  train_command.cpp infer_command.cpp quantize_command.cpp)
erm_target_defaults(erm-model)
target_link_libraries(erm-model PRIVATE erm_cli erm_calibration erm_detection erm_vae erm_vae_file erm_dataset erm_int8 erm_int8_quantizer erm_int8_file erm_int8_write)
