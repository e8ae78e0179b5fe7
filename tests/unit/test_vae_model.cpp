// The VAE around the layers: PyTorch's initialisation, Adam against its formula, float
// inference (no allocation per frame, e_t as the detector defines it) and training (the loss
// falls; threads change the arithmetic's order, not its result).

#include <catch2/catch.hpp>

#include <cmath>
#include <memory>
#include <vector>

#include "algorithms/detection/reconstruction_error.hpp"
#include "algorithms/vae/adam.hpp"
#include "algorithms/vae/float_vae.hpp"
#include "algorithms/vae/parameters.hpp"
#include "algorithms/vae/vae_trainer.hpp"
#include "tests/support/alloc_counter.hpp"

using namespace erm::vae;

namespace {

std::vector<float> initial_parameters(std::uint64_t seed = 7) {
  std::vector<float> p(kParameterCount);
  initialise_parameters(p, seed);
  return p;
}

// Smooth synthetic frames: a sky gradient over a grey road with a shifting band, so that a
// few hundred steps can learn them.
std::vector<erm::hal::Image> synthetic_frames(int count) {
  std::vector<erm::hal::Image> frames(static_cast<std::size_t>(count));
  for (int f = 0; f < count; ++f)
    for (std::size_t r = 0; r < 64; ++r)
      for (std::size_t c = 0; c < 64; ++c) {
        const bool road = r > 32;
        const bool band = road && (c + static_cast<std::size_t>(f) * 3) % 32 < 4;
        frames[static_cast<std::size_t>(f)].at(r, c, 0) = static_cast<std::uint8_t>(road ? (band ? 230 : 90) : 120 + r);
        frames[static_cast<std::size_t>(f)].at(r, c, 1) = static_cast<std::uint8_t>(road ? (band ? 230 : 90) : 160 + r);
        frames[static_cast<std::size_t>(f)].at(r, c, 2) = static_cast<std::uint8_t>(road ? (band ? 200 : 95) : 220);
      }
  return frames;
}

std::vector<const unsigned char*> pointers(const std::vector<erm::hal::Image>& frames) {
  std::vector<const unsigned char*> p;
  for (const auto& f : frames) p.push_back(f.pixels.data());
  return p;
}

}  // namespace

TEST_CASE("initialisation follows PyTorch's bounds per tensor", "[vae]") {
  const auto p = initial_parameters();
  for (const auto& t : kTensors) {
    INFO(t.layer << (t.is_bias ? ".bias" : ".weight"));
    // fan_in = weight.size(1) * kernel area, taken from the weight's shape.
    const TensorInfo& w = t.is_bias ? kTensors[static_cast<std::size_t>(&t - kTensors.data()) - 1] : t;
    double fan_in = w.shape[1];
    if (w.rank == 4) fan_in *= w.shape[2] * w.shape[3];
    const double bound = 1.0 / std::sqrt(fan_in);
    double sum_sq = 0.0, worst = 0.0;
    for (std::size_t k = 0; k < t.count; ++k) {
      worst = std::max(worst, std::abs(double{p[t.offset + k]}));
      sum_sq += double{p[t.offset + k]} * p[t.offset + k];
    }
    CHECK(worst <= bound);
    if (t.count > 1000) CHECK(std::sqrt(sum_sq / static_cast<double>(t.count)) == Approx(bound / std::sqrt(3.0)).epsilon(0.03));
  }
  CHECK(initial_parameters(7) == initial_parameters(7));
  CHECK(initial_parameters(7) != initial_parameters(8));
}

TEST_CASE("standard normal draws have mean 0 and variance 1", "[vae]") {
  erm::base::SplitMix64 rng(3);
  std::vector<float> v(100'001);
  fill_standard_normal(v, rng);
  double mean = 0.0, var = 0.0;
  for (float x : v) mean += x;
  mean /= static_cast<double>(v.size());
  for (float x : v) var += (x - mean) * (x - mean);
  var /= static_cast<double>(v.size());
  CHECK(std::abs(mean) < 0.01);
  CHECK(var == Approx(1.0).epsilon(0.02));
}

TEST_CASE("Adam matches torch.optim.Adam's update written out in double", "[vae]") {
  AdamConfig config;
  config.learning_rate = 0.01;
  Adam adam(2, config);
  std::vector<float> p{1.0f, -2.0f};
  double ref_p[2] = {1.0, -2.0}, m[2] = {0, 0}, v[2] = {0, 0};
  for (int t = 1; t <= 5; ++t) {
    const std::vector<float> g{0.5f * static_cast<float>(t), -0.25f};
    adam.step(p, g);
    adam.finish_step();
    for (int k = 0; k < 2; ++k) {
      m[k] = 0.9 * m[k] + 0.1 * g[static_cast<std::size_t>(k)];
      v[k] = 0.999 * v[k] + 0.001 * g[static_cast<std::size_t>(k)] * g[static_cast<std::size_t>(k)];
      const double m_hat = m[k] / (1 - std::pow(0.9, t)), v_hat = v[k] / (1 - std::pow(0.999, t));
      ref_p[k] -= 0.01 * m_hat / (std::sqrt(v_hat) + 1e-8);
      CHECK(p[static_cast<std::size_t>(k)] == Approx(ref_p[k]).epsilon(1e-6));
    }
  }
  CHECK(adam.steps() == 5);
}

TEST_CASE("float inference: e_t as the detector defines it, no allocation per frame", "[vae]") {
  const auto frames = synthetic_frames(3);
  auto vae = std::make_unique<FloatVae>(initial_parameters());
  const auto e0 = vae->reconstruction_error(frames[0]);
  REQUIRE(e0.ok());
  CHECK(e0.value() == Approx(erm::detection::reconstruction_error(frames[0].pixels, vae->reconstruction()).value()));
  // The same frame through the batch network (batch 3, frame first) gives the same e_t.
  std::vector<float> memory(Workspace::plan(3).end);
  VaeNetwork<float> batch(3, memory);
  batch.load_images(pointers(frames));
  batch.forward(vae->parameters().data(), false);
  double sum = 0.0;
  for (std::size_t c = 0; c < 3; ++c)
    for (std::size_t p = 0; p < 4096; ++p) {
      const double d = 255.0 * batch.reconstruction()[(c * 3) * 4096 + p] - frames[0].pixels[p * 3 + c];
      sum += d * d;
    }
  CHECK(e0.value() == Approx(sum / (255.0 * 255.0)).epsilon(1e-5));  // D1: summed, on [0, 1]

  erm::test::AllocationScope scope;
  for (int k = 0; k < 20; ++k) REQUIRE(vae->reconstruction_error(frames[static_cast<std::size_t>(k % 3)]).ok());
  CHECK(scope.allocations() == 0);
  {  // Positive control: the counter sees an allocation here.
    erm::test::AllocationScope control;
    auto again = std::make_unique<FloatVae>(initial_parameters());
    CHECK(control.allocations() > 0);
  }
}

TEST_CASE("float inference: z = mu repeats exactly; sampling is seeded", "[vae]") {
  const auto frames = synthetic_frames(1);
  auto vae = std::make_unique<FloatVae>(initial_parameters());
  const double mean1 = vae->reconstruction_error(frames[0]).value();
  CHECK(vae->reconstruction_error(frames[0]).value() == mean1);
  vae->sample_latent(5);
  const double s1 = vae->reconstruction_error(frames[0]).value();
  const double s2 = vae->reconstruction_error(frames[0]).value();
  CHECK(s1 != s2);  // new noise every frame
  vae->sample_latent(5);
  CHECK(vae->reconstruction_error(frames[0]).value() == s1);
  vae->use_mean_latent();
  CHECK(vae->reconstruction_error(frames[0]).value() == mean1);
}

TEST_CASE("training lowers the reconstruction error; threads do not change the result", "[vae][train]") {
  const auto frames = synthetic_frames(16);
  const auto ptrs = pointers(frames);
  TrainerConfig config;
  config.batch = 8;
  config.threads = 2;
  VaeTrainer two(config, initial_parameters());
  config.threads = 1;
  VaeTrainer one(config, initial_parameters());
  std::vector<double> before;
  two.reconstruction_errors(ptrs, before);
  REQUIRE(before.size() == 16);
  double first_loss = 0.0, last_loss = 0.0;
  for (int step = 0; step < 40; ++step) {
    const std::span<const unsigned char* const> batch(ptrs.data() + (step % 2) * 8, 8);
    const BatchLoss l2 = two.train_batch(batch);
    const BatchLoss l1 = one.train_batch(batch);
    if (step == 0) {
      CHECK(l2.squared_error == Approx(l1.squared_error).epsilon(1e-5));
      first_loss = l2.squared_error;
    }
    last_loss = l2.squared_error;
  }
  CHECK(last_loss < 0.5 * first_loss);
  std::vector<double> after;
  two.reconstruction_errors(ptrs, after);
  double mean_before = 0.0, mean_after = 0.0;
  for (std::size_t k = 0; k < 16; ++k) {
    mean_before += before[k] / 16;
    mean_after += after[k] / 16;
  }
  CHECK(mean_after < 0.75 * mean_before);
  // One thread and two took the same steps up to float summation order.
  double worst = 0.0;
  for (std::size_t k = 0; k < kParameterCount; k += 997)
    worst = std::max(worst, double{std::abs(two.parameters()[k] - one.parameters()[k])});
  CHECK(worst < 1e-3);
  // reconstruction_errors agrees with float inference frame by frame.
  auto vae = std::make_unique<FloatVae>(two.parameters());
  CHECK(vae->reconstruction_error(frames[5]).value() == Approx(after[5]).epsilon(1e-4));
}
