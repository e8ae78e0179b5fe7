#pragma once
// erm-model: the host tool that prepares what the firmware loads. Each subcommand is one
// function taking the arguments after its name; main() dispatches.

namespace erm::tools {

int calibrate_command(int argc, const char* const* argv);  // ULe from nominal errors
int detect_command(int argc, const char* const* argv);     // replay the detector over an error log
int sample_command(int argc, const char* const* argv);     // synthetic errors from a distribution
int train_command(int argc, const char* const* argv);      // the VAE from nominal frames
int infer_command(int argc, const char* const* argv);      // one frame through the VAE: e_t, reconstruction
int quantize_command(int argc, const char* const* argv);   // the float VAE -> the int8 blob

}  // namespace erm::tools
