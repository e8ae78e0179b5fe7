// erm-model train: trains the VAE (METHOD.md section 3) on a nominal-driving dataset from
// erm-sim dataset, writes the model (safetensors, the PyTorch port's names), a checkpoint
// after every epoch (model + Adam state, for --resume) and a model card (JSON). --init starts
// from a trained model's weights with a fresh Adam state: fine-tuning a model that has no
// checkpoint (the shipped one), e.g. on a dataset with new views.
//
// Validation frames are the dataset's last --validation fraction: a contiguous tail, i.e.
// whole drives the training never saw, not frames interleaved with their neighbours.

#include <algorithm>
#include <charconv>
#include <iomanip>
#include <iostream>
#include <numeric>
#include <sstream>

#include "algorithms/vae/parameters.hpp"
#include "algorithms/vae/vae_trainer.hpp"
#include "hal/base/crc32.hpp"
#include "runtime/host/cli/args.hpp"
#include "runtime/host/cli/atomic_output.hpp"
#include "runtime/host/cli/json_writer.hpp"
#include "runtime/host/cli/message_text.hpp"
#include "runtime/host/cli/number_file.hpp"
#include "runtime/host/cli/progress_bar.hpp"
#include "runtime/host/cli/summary_stats.hpp"
#include "runtime/host/cli/tool_main.hpp"
#include "runtime/host/erm_model/commands.hpp"
#include "runtime/host/model_io/vae_file.hpp"
#include "sim/dataset/dataset_file.hpp"

namespace erm::tools {
namespace {

struct EpochRecord {
  int epoch = 0;
  double train_loss = 0.0, train_squared_error = 0.0, train_kl = 0.0;
  cli::Summary validation;  // e_t: summed squared error on [0, 1]
  double images_per_s = 0.0;
};

std::string strip_suffix(const std::string& path, const std::string& suffix) {
  return path.size() > suffix.size() && path.compare(path.size() - suffix.size(), suffix.size(), suffix) == 0
             ? path.substr(0, path.size() - suffix.size())
             : path;
}

std::string fixed(double v, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

void card_json(std::ostream& out, const cli::Args& args, const sim::Dataset& data, std::uint32_t dataset_crc,
               std::size_t train_frames, std::size_t validation_frames, const vae::TrainerConfig& config,
               const std::vector<EpochRecord>& history, double training_s) {
  cli::JsonWriter json(out);
  json.begin_object().field("format", "erm-vae-card/1").field("architecture", "world-models-vae-64x64-z32");
  json.key("dataset").begin_object().field("path", args.get("dataset")).field("seed", data.seed);
  std::ostringstream crc;
  crc << std::hex << std::setw(8) << std::setfill('0') << dataset_crc;
  json.field("pixels_crc32", crc.str()).field("frames", static_cast<std::uint64_t>(data.frames()));
  json.field("train_frames", static_cast<std::uint64_t>(train_frames))
      .field("validation_frames", static_cast<std::uint64_t>(validation_frames))
      .end_object();
  json.field("epochs", history.empty() ? 0 : history.back().epoch)
      .field("batch", config.batch)
      .field("learning_rate", config.adam.learning_rate)
      .field("kl_weight", config.kl_weight)
      .field("kl_tolerance", config.kl_tolerance)
      .field("seed", config.seed)
      .field("threads", static_cast<std::uint64_t>(config.threads));
  if (args.given("init")) json.field("init_model", args.get("init"));
  if (!history.empty()) {
    const auto& v = history.back().validation;
    json.field("final_validation_mse", v.mean);
    json.key("final_validation_e_t").begin_object().field("mean", v.mean).field("p50", v.median).field("p99", v.p99).field("max", v.max).end_object();
  }
  json.field("training_s", training_s).field("git_revision", args.get("revision"));
  json.key("history").begin_array();
  for (const auto& h : history) {
    // Builder chains are wrapped by hand: with no column limit clang-format would join them.
    // clang-format off
    json.begin_object().field("epoch", h.epoch).field("train_loss", h.train_loss)
        .field("train_squared_error", h.train_squared_error).field("train_kl", h.train_kl)
        .field("validation_mse", h.validation.mean).field("validation_p99", h.validation.p99)
        .field("images_per_s", h.images_per_s).end_object();
    // clang-format on
  }
  json.end_array().end_object();
}

void write_card(const std::string& path, const cli::Args& args, const sim::Dataset& data, std::uint32_t dataset_crc,
                std::size_t train_frames, std::size_t validation_frames, const vae::TrainerConfig& config,
                const std::vector<EpochRecord>& history, double training_s) {
  cli::AtomicOutput out(path);
  card_json(out, args, data, dataset_crc, train_frames, validation_frames, config, history, training_s);
  out.commit();
}

}  // namespace

int train_command(int argc, const char* const* argv) {
  cli::Args args("erm-model train",
                 "Trains the World Models VAE on nominal frames (a dataset from erm-sim dataset) with\n"
                 "Adam: loss = summed squared error over pixels in [0, 1] + kl_weight * KL. Prints a\n"
                 "progress bar per epoch and the validation error e_t (summed squared error on [0, 1]) after each.");
  args.required("dataset", "FILE", "frames from erm-sim dataset")
      .required("out", "MODEL", "the trained model, .safetensors (the PyTorch port's names)")
      .option("epochs", "N", "epochs in all (with --resume or --init: including those already done)", "10")
      .option("batch", "B", "images per Adam step", "32")
      .option("lr", "RATE", "Adam's learning rate", "0.001")
      .option("kl-weight", "W", "weight of the KL term", "1")
      .option("kl-tolerance", "NATS", "World Models' KL floor per latent dimension (0: none; they used 0.5)", "0")
      .option("seed", "S", "seed of the initial weights, the shuffles and the latent noise", "1")
      .option("validation", "FRACTION", "held-out tail of the dataset", "0.05")
      .option("max-frames", "N", "use only the dataset's first N frames (0: all)", "0")
      .option("threads", "T", "threads sharing each batch", "2")
      .option("resume", "CHECKPOINT", "continue from a checkpoint of an earlier run")
      .option("init", "MODEL", "start from a trained model's weights, with a fresh Adam state")
      .option("checkpoint", "FILE", "checkpoint written after every epoch (default: MODEL with .ckpt.safetensors)")
      .option("card", "FILE", "model card (default: MODEL with .card.json)")
      .option("revision", "REV", "source revision recorded in the card (e.g. git rev-parse HEAD)", "unknown")
      .flag("json", "print the epoch history as JSON on stdout");
  if (!args.parse(argc, argv, 2)) return 0;

  vae::TrainerConfig config;
  const int epochs = static_cast<int>(args.get_int("epochs", 1, 100'000));
  config.batch = static_cast<int>(args.get_int("batch", 1, 4096));
  config.adam.learning_rate = args.get_double("lr");
  config.kl_weight = args.get_double("kl-weight");
  config.kl_tolerance = args.get_double("kl-tolerance");
  config.seed = static_cast<std::uint64_t>(args.get_int("seed", 0, 0x7FFF'FFFF'FFFF'FFFF));
  config.threads = static_cast<unsigned>(args.get_int("threads", 1, 64));
  const double validation = args.get_double("validation");
  if (!(config.adam.learning_rate > 0.0)) throw cli::UsageError("--lr: must be > 0, got " + args.get("lr"));
  if (!(config.kl_weight >= 0.0)) throw cli::UsageError("--kl-weight: must be >= 0, got " + args.get("kl-weight"));
  if (!(config.kl_tolerance >= 0.0)) throw cli::UsageError("--kl-tolerance: must be >= 0, got " + args.get("kl-tolerance"));
  if (!(validation >= 0.0 && validation < 1.0))
    throw cli::UsageError("--validation: must be in [0, 1), got " + args.get("validation"));
  const std::string out_path = args.get("out");
  const std::string stem = strip_suffix(out_path, ".safetensors");
  const std::string checkpoint_path = args.given("checkpoint") ? args.get("checkpoint") : stem + ".ckpt.safetensors";
  const std::string card_path = args.given("card") ? args.get("card") : stem + ".card.json";
  for (const auto& path : {out_path, checkpoint_path, card_path}) cli::check_output_path(path);  // before epoch 1

  sim::Dataset data = sim::read_dataset(args.get("dataset"));
  const auto max_frames = static_cast<std::size_t>(args.get_int("max-frames", 0, 1'000'000'000));
  const std::size_t frames = max_frames > 0 ? std::min(max_frames, data.frames()) : data.frames();
  const auto validation_frames = static_cast<std::size_t>(validation * static_cast<double>(frames));
  const std::size_t train_frames = frames - validation_frames;
  if (train_frames < static_cast<std::size_t>(config.batch))
    throw cli::InputError(args.get("dataset") + ": " + std::to_string(train_frames) +
                          " training frames, fewer than one batch of " + std::to_string(config.batch));
  const std::uint32_t dataset_crc = base::crc32_update(0, {data.pixels.data(), frames * hal::kImageValues});
  std::vector<const unsigned char*> train, held_out;
  for (std::size_t k = 0; k < frames; ++k) (k < train_frames ? train : held_out).push_back(data.frame(k));

  // Start: fresh weights, or a checkpoint's weights and Adam state.
  std::vector<float> params(vae::kParameterCount);
  int first_epoch = 0;
  model_io::VaeCheckpoint resumed;
  if (args.given("resume") && args.given("init")) throw cli::UsageError("--init: not with --resume");
  const std::string start = args.given("init") ? args.get("init") : args.given("resume") ? args.get("resume")
                                                                                         : "";
  if (args.given("init")) {
    model_io::VaeFile init = cli::value_or_throw(model_io::read_vae(start));
    params = std::move(init.parameters);
    // The epochs it was trained for, when it says (ours do): numbering continues from there.
    if (const auto found = init.metadata.find("erm.epochs"); found != init.metadata.end()) {
      const std::string& text = found->second;
      const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), first_epoch);
      if (error != std::errc{} || end != text.data() + text.size() || first_epoch < 0)
        throw cli::InputError(start + ": metadata erm.epochs: not an epoch count, got " + cli::quote(text));
    }
  } else if (args.given("resume")) {
    resumed = model_io::read_vae_checkpoint(start).value();
    params = resumed.model.parameters;
    first_epoch = resumed.epochs_done;
  } else {
    vae::initialise_parameters(params, config.seed);
  }
  if (first_epoch >= epochs)
    throw cli::UsageError("--epochs: " + std::to_string(epochs) + " are already done in " + start);
  vae::VaeTrainer trainer(config, std::move(params));
  if (args.given("resume")) {
    trainer.optimiser().first_moment() = std::move(resumed.first_moment);
    trainer.optimiser().second_moment() = std::move(resumed.second_moment);
    trainer.optimiser().set_steps(resumed.adam_steps);
  }

  std::cerr << "erm-model train: " << train_frames << " training and " << validation_frames << " validation frames, "
            << config.threads << " threads, epochs " << first_epoch + 1 << ".." << epochs << "\n";
  std::vector<EpochRecord> history;
  std::vector<std::size_t> order(train_frames);
  std::vector<const unsigned char*> batch;
  const auto started = std::chrono::steady_clock::now();
  for (int epoch = first_epoch + 1; epoch <= epochs; ++epoch) {
    // Shuffle and noise seeded by (seed, epoch): a resumed run takes the same batches.
    std::iota(order.begin(), order.end(), std::size_t{0});
    base::SplitMix64 shuffle(config.seed ^ (0x5DEE'CE66'DULL * static_cast<std::uint64_t>(epoch)));
    for (std::size_t k = order.size(); k > 1; --k) std::swap(order[k - 1], order[shuffle.next() % k]);
    trainer.reseed_noise(config.seed + static_cast<std::uint64_t>(epoch));

    cli::ProgressBar bar("epoch " + std::to_string(epoch) + "/" + std::to_string(epochs), train_frames);
    EpochRecord record;
    record.epoch = epoch;
    std::size_t done = 0;
    while (done < train_frames) {
      const std::size_t n = std::min<std::size_t>(static_cast<std::size_t>(config.batch), train_frames - done);
      batch.clear();
      for (std::size_t k = 0; k < n; ++k) batch.push_back(train[order[done + k]]);
      const vae::BatchLoss loss = trainer.train_batch(batch);
      const double weight = static_cast<double>(n);
      record.train_squared_error += loss.squared_error * weight;
      record.train_kl += loss.kl * weight;
      done += n;
      bar.update(done, "loss " + fixed((record.train_squared_error + config.kl_weight * record.train_kl) /
                                           static_cast<double>(done),
                                       1));
    }
    record.images_per_s = static_cast<double>(train_frames) / bar.elapsed_s();
    record.train_squared_error /= static_cast<double>(train_frames);
    record.train_kl /= static_cast<double>(train_frames);
    record.train_loss = record.train_squared_error + config.kl_weight * record.train_kl;
    std::vector<double> errors;
    trainer.reconstruction_errors(held_out, errors);
    record.validation = cli::summarize(errors);
    bar.finish("loss " + fixed(record.train_loss, 1) + ", validation e_t mean " + fixed(record.validation.mean, 2) +
               " p99 " + fixed(record.validation.p99, 2) + ", " + fixed(record.images_per_s, 0) + " img/s");
    history.push_back(record);

    // Everything written after every epoch (each file atomically): stopping a long run loses
    // at most the epoch in progress, and the model and card are always those of the last one.
    model_io::VaeCheckpoint checkpoint;
    checkpoint.model.parameters = trainer.parameters();
    checkpoint.first_moment = trainer.optimiser().first_moment();
    checkpoint.second_moment = trainer.optimiser().second_moment();
    checkpoint.adam_steps = trainer.optimiser().steps();
    checkpoint.epochs_done = epoch;
    cli::value_or_throw(model_io::write_vae_checkpoint(checkpoint_path, checkpoint));
    const double training_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    const model_io::Metadata metadata{{"format", "pt"},
                                      {"erm.architecture", "world-models-vae-64x64-z32"},
                                      {"erm.epochs", std::to_string(epoch)},
                                      {"erm.dataset_seed", std::to_string(data.seed)}};
    cli::value_or_throw(model_io::write_vae(out_path, trainer.parameters(), metadata));
    write_card(card_path, args, data, dataset_crc, train_frames, validation_frames, config, history, training_s);
  }
  const double training_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  std::cerr << "wrote " << out_path << ", " << card_path << " and " << checkpoint_path << "\n";

  if (args.given("json")) {
    cli::JsonWriter json(std::cout);
    json.begin_object().field("model", out_path).field("training_s", training_s).key("epochs").begin_array();
    for (const auto& h : history)
      // clang-format off
      json.begin_object().field("epoch", h.epoch).field("train_loss", h.train_loss)
          .field("validation_mse", h.validation.mean).field("images_per_s", h.images_per_s).end_object();
    // clang-format on
    json.end_array().end_object();
  }
  return 0;
}

}  // namespace erm::tools
