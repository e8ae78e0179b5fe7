// erm-sim: renders, runs and pictures the simulator's scenarios.

#include "runtime/host/cli/subcommands.hpp"
#include "sim/tools/erm_sim/commands.hpp"

int main(int argc, char** argv) {
  static constexpr erm::cli::Subcommand kCommands[] = {
      {"render", erm::sim_tool::render_command, "a camera frame: a scenario at a distance, or a bare pose -> PNG"},
      {"contact-sheet", erm::sim_tool::contact_sheet_command, "all scenarios at their trigger distance -> one PNG"},
      {"scenario", erm::sim_tool::scenario_command, "one run with the responder none|random; its outcome"},
      {"plot", erm::sim_tool::plot_command, "one run drawn from above (road, obstacle, path by driver) -> PNG"},
      {"error-profile", erm::sim_tool::error_profile_command, "the VAE's e_t along every approach, with and without the obstacle"},
      {"experiment", erm::sim_tool::experiment_command, "the paper's campaign for one test speed: Table 1"},
      {"detector-study", erm::sim_tool::detector_study_command, "detectors calibrated to false alarms per hour, their ROC, the product default"},
      {"ecu", erm::sim_tool::ecu_command, "erm-ecu's firmware node and the simulated vehicle of one scenario, in one process"},
      {"serve", erm::sim_tool::serve_command, "the simulated vehicle of one scenario as its own process, for erm-ecu on CAN"},
      {"dataset", erm::sim_tool::dataset_command, "nominal driving frames for VAE training -> dataset file"},
  };
  return erm::cli::run_subcommands("erm-sim", "The vehicle simulator's host tool.", kCommands, argc, argv);
}
