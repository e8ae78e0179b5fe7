// erm-model infer: one camera frame through the VAE: prints e_t and writes the reconstruction.

#include <cmath>
#include <iostream>
#include <memory>

#include "algorithms/vae/float_vae.hpp"
#include "runtime/cli/args.hpp"
#include "runtime/cli/json_writer.hpp"
#include "runtime/cli/number_file.hpp"
#include "runtime/cli/png_io.hpp"
#include "runtime/model_io/vae_file.hpp"
#include "runtime/tools/erm_model/commands.hpp"

namespace erm::tools {

int infer_command(int argc, const char* const* argv) {
  cli::Args args("erm-model infer",
                 "Reconstructs a 64x64 RGB PNG with the VAE (z = mu unless --sample) and prints e_t,\n"
                 "the mean squared pixel error on the 0-255 scale (the detector's input).");
  args.required("model", "MODEL", "the VAE, .safetensors (erm-model train, or PyTorch's state_dict)")
      .required("image", "PNG", "a 64x64 RGB (or grey/palette, converted) PNG")
      .option("out", "PNG", "write the reconstruction here")
      .option("scale", "K", "scale the written reconstruction up K times", "1")
      .option("sample", "SEED", "z = mu + sigma * eps with eps seeded by SEED, instead of z = mu")
      .flag("json", "print {\"error\": e_t, ...} as JSON");
  if (!args.parse(argc, argv, 2)) return 0;
  const int scale = static_cast<int>(args.get_int("scale", 1, 64));

  const cli::RgbImage png = cli::read_png(args.get("image"));
  if (png.width != static_cast<int>(hal::kImageWidth) || png.height != static_cast<int>(hal::kImageHeight))
    throw cli::InputError(args.get("image") + ": " + std::to_string(png.width) + "x" + std::to_string(png.height) +
                          " pixels; the VAE reads 64x64 camera frames");
  auto frame = std::make_unique<hal::Image>();
  std::copy(png.pixels.begin(), png.pixels.end(), frame->pixels.begin());

  auto vae = std::make_unique<vae::FloatVae>(model_io::read_vae(args.get("model")).value().parameters);
  if (args.given("sample")) vae->sample_latent(static_cast<std::uint64_t>(args.get_int("sample", 0, 0x7FFF'FFFF'FFFF'FFFF)));
  const auto error = vae->reconstruction_error(*frame);
  if (!error.ok()) throw cli::InputError(args.get("model") + ": the reconstruction is not finite (NaN or Inf weights?)");

  if (args.given("out")) {
    cli::RgbImage recon(png.width, png.height);
    for (std::size_t k = 0; k < recon.pixels.size(); ++k)
      recon.pixels[k] = static_cast<std::uint8_t>(std::lround(255.0f * vae->reconstruction()[k]));
    cli::write_png(args.get("out"), scale > 1 ? cli::scale_nearest(recon, scale) : recon);
  }
  if (args.given("json")) {
    cli::JsonWriter json(std::cout);
    json.begin_object().field("error", error.value()).field("image", args.get("image")).field("model", args.get("model"));
    json.key("mu").begin_array();
    for (float m : vae->mu()) json.value(static_cast<double>(m));
    json.end_array().end_object();
  } else {
    std::cout << "e_t " << error.value() << "\n";
  }
  return 0;
}

}  // namespace erm::tools
