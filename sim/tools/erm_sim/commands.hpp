#pragma once
// erm-sim: the simulator's host tool. One function per subcommand; main() dispatches.

namespace erm::sim_tool {

int render_command(int argc, const char* const* argv);          // one camera frame: a scenario or a pose
int contact_sheet_command(int argc, const char* const* argv);   // the nine scenarios in one picture
int scenario_command(int argc, const char* const* argv);        // one run in-process, its outcome
int dataset_command(int argc, const char* const* argv);         // nominal driving frames for training
int plot_command(int argc, const char* const* argv);            // one run drawn from above
int error_profile_command(int argc, const char* const* argv);   // the VAE's e_t along the nine approaches
int experiment_command(int argc, const char* const* argv);      // the paper's campaign, Table 1
int detector_study_command(int argc, const char* const* argv);  // detectors calibrated per hour, their ROC
int ecu_command(int argc, const char* const* argv);             // the firmware node and the vehicle in one process
int serve_command(int argc, const char* const* argv);           // the vehicle as its own process, on CAN and shared memory

}  // namespace erm::sim_tool
