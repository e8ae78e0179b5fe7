// erm-model quantize: the float VAE -> the int8 model blob the firmware loads (.ermq), with
// activation ranges calibrated on nominal frames, and a report of what quantisation costs:
// per-layer signal-to-quantisation-noise and the relative e_t error on held-out frames.

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>

#include "algorithms/int8/int8_vae.hpp"
#include "algorithms/int8/quantizer.hpp"
#include "algorithms/vae/float_vae.hpp"
#include "runtime/host/cli/args.hpp"
#include "runtime/host/cli/json_writer.hpp"
#include "runtime/host/cli/summary_stats.hpp"
#include "runtime/host/cli/tool_main.hpp"
#include "runtime/host/erm_model/commands.hpp"
#include "runtime/host/model_io/int8_write.hpp"
#include "runtime/host/model_io/vae_file.hpp"
#include "sim/dataset/dataset_file.hpp"

namespace erm::tools {
namespace {

std::string layer_name(std::size_t l) {
  const auto& s = int8::kLayers[l];
  return std::string(s.kind == int8::LayerKind::dense ? s.dense.name : s.conv.name);
}

}  // namespace

int quantize_command(int argc, const char* const* argv) {
  cli::Args args("erm-model quantize",
                 "Quantises the VAE to int8 (TFLite's scheme: per-channel symmetric weights, per-tensor\n"
                 "asymmetric activations calibrated on nominal frames) and writes the model blob.\n"
                 "Reports per-layer SQNR and the e_t error against the float model on held-out frames.");
  args.required("model", "MODEL", "the float VAE, .safetensors")
      .required("calib", "DATASET", "nominal frames (erm-sim dataset)")
      .required("out", "BLOB", "the int8 model, .ermq")
      .option("frames", "N", "calibration frames, spread evenly over the dataset's first 90%", "512")
      .option("check-frames", "N", "held-out frames (its last 10%) for the accuracy report", "256")
      .option("percentile", "P", "activation range: 1 = min/max, else the P and 1-P quantiles", "1")
      .flag("json", "print the report as JSON");
  if (!args.parse(argc, argv, 2)) return 0;
  const double percentile = args.get_double("percentile");
  if (!(percentile > 0.9 && percentile <= 1.0))
    throw cli::UsageError("--percentile: must be in (0.9, 1], got " + args.get("percentile"));
  const auto calib_count = static_cast<std::size_t>(args.get_int("frames", 1, 100'000));
  const auto check_count = static_cast<std::size_t>(args.get_int("check-frames", 1, 100'000));

  const auto params = cli::value_or_throw(model_io::read_vae(args.get("model"))).parameters;
  const sim::Dataset data = sim::read_dataset(args.get("calib"));
  const std::size_t split = data.frames() * 9 / 10;
  if (split < 1 || data.frames() - split < 1)
    throw cli::InputError(args.get("calib") + ": " + std::to_string(data.frames()) + " frames, too few to calibrate and check");
  std::vector<const unsigned char*> calib, check;
  for (std::size_t k = 0; k < std::min(calib_count, split); ++k) calib.push_back(data.frame(k * split / std::min(calib_count, split)));
  for (std::size_t k = 0; k < std::min(check_count, data.frames() - split); ++k)
    check.push_back(data.frame(split + k * (data.frames() - split) / std::min(check_count, data.frames() - split)));

  int8::QuantizeOptions options;
  options.percentile = percentile;
  const int8::QuantizeResult q = int8::quantize(params, calib, options);
  const std::uint64_t bytes = cli::value_or_throw(model_io::write_int8_model(args.get("out"), q.model));

  // Accuracy on the held-out frames: e_t relative error, and per-layer SQNR.
  auto float_vae = std::make_unique<vae::FloatVae>(params);
  auto int8_vae = std::make_unique<int8::Int8Vae>(q.model);
  std::vector<double> relative;
  std::array<double, int8::kLayerCount> signal{}, noise{};
  auto frame = std::make_unique<hal::Image>();
  for (const unsigned char* pixels : check) {
    std::copy(pixels, pixels + hal::kImageValues, frame->pixels.begin());
    const double ef = float_vae->reconstruction_error(*frame).value();
    const double ei = int8_vae->reconstruction_error(*frame).value();
    relative.push_back(std::abs(ei - ef) / ef);
    const auto reference = int8::float_layer_outputs(params, std::span<const unsigned char* const>(&pixels, 1));
    for (std::size_t l = 0; l < int8::kLayerCount; ++l) {
      const auto stored = int8_vae->layer_output(l);
      const auto& quant = q.model.layers[l].output;
      for (std::size_t k = 0; k < stored.size(); ++k) {
        const double f = reference[l][k];
        const double d = quant.scale * (static_cast<double>(stored[k]) - 128.0 - quant.zero_point);
        signal[l] += f * f;
        noise[l] += (f - d) * (f - d);
      }
    }
  }
  const cli::Summary rel = cli::summarize(relative);
  auto sqnr_db = [&](std::size_t l) { return 10.0 * std::log10(signal[l] / std::max(noise[l], 1e-30)); };

  if (args.given("json")) {
    cli::JsonWriter json(std::cout);
    // Builder chains are wrapped by hand: with no column limit clang-format would join them.
    // clang-format off
    json.begin_object().field("out", args.get("out")).field("bytes", bytes).field("percentile", percentile)
        .field("calibration_frames", static_cast<std::uint64_t>(calib.size()))
        .field("check_frames", static_cast<std::uint64_t>(check.size()));
    // clang-format on
    json.key("error_relative").begin_object().field("p50", rel.median).field("p99", rel.p99).field("max", rel.max).end_object();
    json.key("layers").begin_array();
    for (std::size_t l = 0; l < int8::kLayerCount; ++l)
      // clang-format off
      json.begin_object().field("name", layer_name(l)).field("range_lo", q.ranges[l].lo).field("range_hi", q.ranges[l].hi)
          .field("scale", static_cast<double>(q.model.layers[l].output.scale))
          .field("zero_point", q.model.layers[l].output.zero_point).field("sqnr_db", sqnr_db(l)).end_object();
    // clang-format on
    json.end_array().end_object();
  } else {
    std::cout << "wrote " << args.get("out") << " (" << bytes << " bytes), calibrated on " << calib.size()
              << " frames, checked on " << check.size() << "\n";
    std::cout << "layer                 range                 scale      zp   SQNR dB\n";
    for (std::size_t l = 0; l < int8::kLayerCount; ++l)
      std::cout << std::left << std::setw(20) << layer_name(l) << std::right << std::fixed << std::setprecision(3)
                << std::setw(9) << q.ranges[l].lo << " .. " << std::setw(8) << q.ranges[l].hi << std::setprecision(5)
                << std::setw(11) << q.model.layers[l].output.scale << std::setw(6) << q.model.layers[l].output.zero_point
                << std::setprecision(1) << std::setw(9) << sqnr_db(l) << "\n";
    std::cout << std::setprecision(2) << "|e_int8 - e_float| / e_float: median " << 100 * rel.median << "%, p99 "
              << 100 * rel.p99 << "%, max " << 100 * rel.max << "%\n";
  }
  return 0;
}

}  // namespace erm::tools
