# The allocation counter: OBJECT libraries, so the replacement operator new/malloc are always
# linked in (a static archive member would only be pulled in if referenced by name).
add_library(erm_alloc_counter OBJECT support/alloc_counter.cpp)
erm_target_defaults(erm_alloc_counter)

# Test support: one Catch2 main, compiled once for all tests (Catch2's code: not held to our
# warning flags).
add_library(erm_test_support OBJECT support/catch_main.cpp)
target_include_directories(erm_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(erm_test_support PUBLIC Catch2::Catch2)

# The independent reference for the acquisition maximiser (unit test and erm-bench bo).
add_library(erm_acquisition_reference STATIC support/acquisition_reference.cpp)
erm_target_defaults(erm_acquisition_reference)
target_link_libraries(erm_acquisition_reference PUBLIC erm_bo PRIVATE NLopt::nlopt)

# The firmware's suite: what the aarch64 tree builds and runs under qemu (preset aarch64, make
# ecu): erm-ecu, the tests labelled "firmware" (the firmware's own code; the closed loops with
# the simulated vehicle), and the tools those use (erm-sim for the closed loop, erm-bench tick).
add_custom_target(erm_firmware_suite)
add_dependencies(erm_firmware_suite erm-ecu erm-sim erm-bench)

# erm_unit_test(NAME SOURCES ... LIBS ... [LABELS ...]): a Catch2 executable in <build>/tests,
# registered with CTest under label "unit" (plus any LABELS given; "firmware" puts it in the
# firmware's suite).
function(erm_unit_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  erm_target_defaults(${name})
  target_link_libraries(${name} PRIVATE erm_test_support erm_alloc_counter ${T_LIBS})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES LABELS "unit;${T_LABELS}")
  if("firmware" IN_LIST T_LABELS)
    add_dependencies(erm_firmware_suite ${name})
  endif()
endfunction()

erm_unit_test(erm_test_base SOURCES unit/test_fixed_containers.cpp unit/test_alloc_counter.cpp unit/test_base_values.cpp LIBS erm_base LABELS firmware)
erm_unit_test(erm_test_hal SOURCES unit/test_action.cpp unit/test_can_frame.cpp LIBS erm_hal_types LABELS firmware)
erm_unit_test(erm_test_cli SOURCES unit/test_cli.cpp LIBS erm_cli)
erm_unit_test(erm_test_cli_files SOURCES unit/test_cli_files.cpp LIBS erm_cli)
erm_unit_test(erm_test_json_png SOURCES unit/test_json_value.cpp unit/test_png_io.cpp LIBS erm_cli PNG::PNG)
erm_unit_test(erm_test_detection SOURCES unit/test_detection.cpp LIBS erm_detection Eigen3::Eigen LABELS firmware)
erm_unit_test(erm_test_corridor SOURCES unit/test_corridor.cpp LIBS erm_detection erm_render)
erm_unit_test(erm_test_calibration SOURCES unit/test_calibration.cpp LIBS erm_calibration)
erm_unit_test(erm_test_gp SOURCES unit/test_gp.cpp LIBS erm_gp erm_gp_fit Eigen3::Eigen NLopt::nlopt LABELS firmware)
erm_unit_test(erm_test_bo SOURCES unit/test_bo.cpp LIBS erm_bo erm_acquisition_reference LABELS firmware)
erm_unit_test(erm_test_sim_geometry SOURCES unit/test_sim_geometry.cpp LIBS erm_sim_geometry)
erm_unit_test(erm_test_vehicle SOURCES unit/test_vehicle.cpp LIBS erm_vehicle)
erm_unit_test(erm_test_world SOURCES unit/test_world.cpp LIBS erm_world)
erm_unit_test(erm_test_scenario SOURCES unit/test_scenario.cpp LIBS erm_scenario)
target_compile_definitions(erm_test_scenario PRIVATE ERM_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sim/scenarios")
erm_unit_test(erm_test_episode SOURCES unit/test_episode.cpp LIBS erm_episode erm_simulator)
target_compile_definitions(erm_test_episode PRIVATE ERM_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sim/scenarios")
erm_unit_test(erm_test_dataset SOURCES unit/test_dataset.cpp LIBS erm_dataset)
erm_unit_test(erm_test_render SOURCES unit/test_render.cpp LIBS erm_render erm_vehicle)
erm_unit_test(erm_test_vae_layers SOURCES unit/test_vae_layers.cpp LIBS erm_vae)
erm_unit_test(erm_test_vae_model SOURCES unit/test_vae_model.cpp LIBS erm_vae erm_detection)
erm_unit_test(erm_test_safetensors SOURCES unit/test_safetensors.cpp LIBS erm_safetensors)
erm_unit_test(erm_test_vae_file SOURCES unit/test_vae_file.cpp LIBS erm_vae_file)
erm_unit_test(erm_test_model_blob SOURCES unit/test_model_blob.cpp LIBS erm_int8 LABELS firmware)
erm_unit_test(erm_test_experiment SOURCES unit/test_experiment.cpp LIBS erm_experiment erm_scenario)
target_compile_definitions(erm_test_experiment PRIVATE ERM_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sim/scenarios")
erm_unit_test(erm_test_detector_study SOURCES unit/test_detector_study.cpp LIBS erm_experiment erm_observation_loader erm_scenario erm_cli
  LABELS integration)
target_compile_definitions(erm_test_detector_study PRIVATE ERM_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sim/scenarios"
  ERM_MODEL_PATH="${PROJECT_SOURCE_DIR}/runtime/models/vae.ermq"
  ERM_THRESHOLDS_PATH="${PROJECT_SOURCE_DIR}/runtime/models/vae.thresholds.json")
erm_unit_test(erm_test_thresholds SOURCES unit/test_thresholds.cpp LIBS erm_experiment erm_cli)
erm_unit_test(erm_test_int8 SOURCES unit/test_int8.cpp LIBS erm_int8 erm_int8_quantizer erm_vae LABELS firmware)
erm_unit_test(erm_test_supervisor SOURCES unit/test_supervisor.cpp
  LIBS erm_executive erm_clock_drivers erm_bo erm_vae erm_int8 erm_int8_quantizer LABELS firmware)
erm_unit_test(erm_test_executive SOURCES unit/test_executive.cpp
  LIBS erm_executive erm_clock_drivers erm_rt_setup erm_telemetry_io erm_cli LABELS firmware)
erm_unit_test(erm_test_codec SOURCES unit/test_codec.cpp LIBS erm_codec LABELS firmware)
target_compile_definitions(erm_test_codec PRIVATE ERM_DBC_PATH="${PROJECT_SOURCE_DIR}/runtime/codec/erm.dbc")
erm_unit_test(erm_test_drivers SOURCES unit/test_loopback_can.cpp unit/test_frame_mailbox.cpp LIBS erm_can_loopback erm_camera_drivers erm_clock_drivers LABELS firmware)
erm_unit_test(erm_test_shm_camera SOURCES unit/test_shm_frame_channel.cpp LIBS erm_shm_camera LABELS firmware)
erm_unit_test(erm_test_candump_log SOURCES unit/test_candump_log.cpp LIBS erm_can_log erm_can_loopback erm_clock_drivers LABELS firmware)
erm_unit_test(erm_test_socketcan_frames SOURCES unit/test_socketcan_frames.cpp LIBS erm_socketcan LABELS firmware socketcan)
erm_unit_test(erm_test_ecu_closed_loop SOURCES unit/test_ecu_closed_loop.cpp
  LIBS erm_ecu erm_observation_loader erm_sim_plant erm_experiment erm_can_loopback erm_camera_drivers erm_clock_drivers
  LABELS firmware integration)
target_compile_definitions(erm_test_ecu_closed_loop PRIVATE ERM_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sim/scenarios"
  ERM_MODEL_PATH="${PROJECT_SOURCE_DIR}/runtime/models/vae.ermq"
  ERM_THRESHOLDS_PATH="${PROJECT_SOURCE_DIR}/runtime/models/vae.thresholds.json")
erm_unit_test(erm_test_lockstep SOURCES unit/test_lockstep.cpp
  LIBS erm_ecu erm_ecu_lockstep erm_observation_loader erm_sim_plant erm_experiment erm_can_loopback erm_camera_drivers erm_shm_camera erm_clock_drivers
  LABELS firmware integration)
target_compile_definitions(erm_test_lockstep PRIVATE ERM_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sim/scenarios"
  ERM_MODEL_PATH="${PROJECT_SOURCE_DIR}/runtime/models/vae.ermq"
  ERM_THRESHOLDS_PATH="${PROJECT_SOURCE_DIR}/runtime/models/vae.thresholds.json")

add_subdirectory(contract)
add_subdirectory(bench)
add_subdirectory(cli)
add_subdirectory(bus)
add_subdirectory(hil)
add_subdirectory(fuzz)
add_subdirectory(cross)
add_subdirectory(cmake)
add_subdirectory(setup)

# Every C++ file against .clang-format (toolchain/check-style.sh --help; about 40 s).
add_test(NAME style COMMAND ${PROJECT_SOURCE_DIR}/toolchain/check-style.sh --all WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(style PROPERTIES LABELS "style")
