// erm-model: prepares what the firmware loads (the VAE and its detection thresholds).

#include "runtime/host/cli/subcommands.hpp"
#include "runtime/host/erm_model/commands.hpp"

int main(int argc, char** argv) {
  static constexpr erm::cli::Subcommand kCommands[] = {
      {"calibrate", erm::tools::calibrate_command, "fit nominal errors, print the threshold ULe"},
      {"detect", erm::tools::detect_command, "run the emergency detector over an error series"},
      {"sample", erm::tools::sample_command, "draw synthetic errors from a distribution"},
      {"train", erm::tools::train_command, "train the VAE on nominal frames (erm-sim dataset)"},
      {"infer", erm::tools::infer_command, "one PNG through the VAE: e_t and the reconstruction"},
      {"quantize", erm::tools::quantize_command, "the float VAE -> the int8 model blob (.ermq)"},
  };
  return erm::cli::run_subcommands(
      "erm-model", "Prepares what the firmware loads: the VAE and its detection thresholds.",
      kCommands, argc, argv);
}
