// erm-model infer: one camera frame through the VAE: prints e_t and writes the reconstruction.

#include <cmath>
#include <iostream>
#include <memory>

#include "algorithms/int8/int8_vae.hpp"
#include "algorithms/vae/float_vae.hpp"
#include "runtime/host/cli/args.hpp"
#include "runtime/host/cli/json_writer.hpp"
#include "runtime/host/cli/number_file.hpp"
#include "runtime/host/cli/png_io.hpp"
#include "runtime/host/cli/tool_main.hpp"
#include "runtime/host/erm_model/commands.hpp"
#include "runtime/host/model_io/vae_file.hpp"
#include "runtime/model_io/int8_file.hpp"

namespace erm::tools {

int infer_command(int argc, const char* const* argv) {
  cli::Args args("erm-model infer",
                 "Reconstructs a 64x64 RGB PNG with the VAE (z = mu unless --sample) and prints e_t,\n"
                 "the summed squared error over the 12,288 values on [0, 1] (the detector's input, METHOD.md D1).");
  args.required("model", "MODEL", "the VAE: .safetensors (float; erm-model train or PyTorch's state_dict) or .ermq (int8)")
      .required("image", "PNG", "a 64x64 RGB (or grey/palette, converted) PNG")
      .option("out", "PNG", "write the reconstruction here")
      .option("scale", "K", "scale the written reconstruction up K times", "1")
      .option("sample", "SEED", "z = mu + sigma * eps with eps seeded by SEED, instead of z = mu")
      .flag("json", "print {\"error\": e_t, ...} as JSON");
  if (!args.parse(argc, argv, 2)) return 0;
  const int scale = static_cast<int>(args.get_int("scale", 1, 64));

  // The size is checked on the header, before a pixel is decoded: a small file can claim a huge image.
  const cli::RgbImage png = cli::read_png(args.get("image"), [](int width, int height) -> std::string {
    if (width == static_cast<int>(hal::kImageWidth) && height == static_cast<int>(hal::kImageHeight)) return "";
    return std::to_string(width) + "x" + std::to_string(height) + " pixels; the VAE reads 64x64 camera frames";
  });
  auto frame = std::make_unique<hal::Image>();
  std::copy(png.pixels.begin(), png.pixels.end(), frame->pixels.begin());

  // .ermq: the int8 model the firmware runs; anything else: the float model in safetensors.
  const std::string model_path = args.get("model");
  const bool is_int8 = model_io::is_int8_model_path(model_path);
  std::vector<float> recon(hal::kImageValues), mu;
  double error = 0.0;
  if (is_int8) {
    if (args.given("sample")) throw cli::UsageError("--sample: the int8 model runs z = mu only");
    auto model = std::make_unique<int8::Int8Vae>(cli::value_or_throw(model_io::read_int8_model(model_path)));
    error = model->reconstruction_error(*frame).value();
    for (std::size_t k = 0; k < recon.size(); ++k) recon[k] = static_cast<float>(model->reconstruction()[k]) / 255.0f;
    const auto m = model->mu();
    mu.assign(m.begin(), m.end());
  } else {
    auto model = std::make_unique<vae::FloatVae>(cli::value_or_throw(model_io::read_vae(model_path)).parameters);
    if (args.given("sample")) model->sample_latent(static_cast<std::uint64_t>(args.get_int("sample", 0, 0x7FFF'FFFF'FFFF'FFFF)));
    const auto e = model->reconstruction_error(*frame);
    if (!e.ok()) throw cli::InputError(model_path + ": the reconstruction is not finite (NaN or Inf weights?)");
    error = e.value();
    recon.assign(model->reconstruction().begin(), model->reconstruction().end());
    mu.assign(model->mu().begin(), model->mu().end());
  }

  if (args.given("out")) {
    cli::RgbImage image(png.width, png.height);
    for (std::size_t k = 0; k < image.pixels.size(); ++k)
      image.pixels[k] = static_cast<std::uint8_t>(std::lround(255.0f * recon[k]));
    cli::write_png(args.get("out"), scale > 1 ? cli::scale_nearest(image, scale) : image);
  }
  if (args.given("json")) {
    cli::JsonWriter json(std::cout);
    json.begin_object().field("error", error).field("image", args.get("image")).field("model", model_path).field("precision", is_int8 ? "int8" : "float");
    json.key("mu").begin_array();
    for (float m : mu) json.value(static_cast<double>(m));
    json.end_array().end_object();
  } else {
    std::cout << "e_t " << error << "\n";
  }
  return 0;
}

}  // namespace erm::tools
