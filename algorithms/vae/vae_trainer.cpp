#include "algorithms/vae/vae_trainer.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <thread>

#include "algorithms/vae/parameters.hpp"

namespace erm::vae {

VaeTrainer::VaeTrainer(const TrainerConfig& config, std::vector<float> params)
    : config_(config), params_(std::move(params)), adam_(kParameterCount, config.adam), noise_rng_(config.seed) {
  config_.threads = std::max(1u, config_.threads);
  config_.batch = std::max(1, config_.batch);
  Eigen::initParallel();
  workers_.resize(config_.threads);
  const std::size_t memory = Workspace::plan(share_capacity()).end;
  for (auto& w : workers_) {
    w.memory.assign(memory, 0.0f);
    w.grad.assign(kParameterCount, 0.0f);
  }
}

int VaeTrainer::share_capacity() const noexcept {
  const int threads = static_cast<int>(config_.threads);
  return (config_.batch + threads - 1) / threads;
}

// Runs task(worker index) on every worker, worker 0 on the calling thread.
template <class Task>
void VaeTrainer::on_all_threads(Task&& task) {
  std::vector<std::thread> helpers;
  helpers.reserve(workers_.size() - 1);
  for (unsigned w = 1; w < workers_.size(); ++w) helpers.emplace_back([&task, w] { task(w); });
  task(0u);
  for (auto& t : helpers) t.join();
}

BatchLoss VaeTrainer::train_batch(std::span<const unsigned char* const> frames) {
  const auto total = static_cast<int>(std::min<std::size_t>(frames.size(), static_cast<std::size_t>(config_.batch)));
  if (total == 0) return {};
  const int capacity = share_capacity();
  // Noise drawn here, in image order, so a run's numbers do not depend on the thread count.
  std::vector<float> noise(static_cast<std::size_t>(total * kLatentSize));
  fill_standard_normal(noise, noise_rng_);

  on_all_threads([&](unsigned w) {
    Worker& worker = workers_[w];
    const int first = static_cast<int>(w) * capacity;
    worker.images = std::clamp(total - first, 0, capacity);
    if (worker.images == 0) return;
    VaeNetwork<float> net(worker.images, worker.memory);
    net.load_images(frames.subspan(static_cast<std::size_t>(first), static_cast<std::size_t>(worker.images)));
    // noise() is latent x batch (row = latent dimension); the draw is image-major.
    for (int b = 0; b < worker.images; ++b)
      for (int j = 0; j < kLatentSize; ++j)
        net.noise()[j * worker.images + b] = noise[static_cast<std::size_t>((first + b) * kLatentSize + j)];
    net.forward(params_.data(), true);
    worker.loss = net.loss(config_.kl_weight, config_.kl_tolerance);
    net.backward(params_.data(), worker.grad.data(), true, config_.kl_weight, config_.kl_tolerance);
  });

  // Average the shares' gradients into worker 0's, weighted by their image counts, and step;
  // each thread takes its slice of the parameters.
  on_all_threads([&](unsigned part) {
    const std::size_t n = kParameterCount, begin = n * part / workers_.size(), end = n * (part + 1) / workers_.size();
    std::vector<float>& sum = workers_[0].grad;
    const float w0 = static_cast<float>(workers_[0].images) / static_cast<float>(total);
    for (std::size_t k = begin; k < end; ++k) sum[k] *= w0;
    for (std::size_t w = 1; w < workers_.size(); ++w) {
      if (workers_[w].images == 0) continue;
      const float weight = static_cast<float>(workers_[w].images) / static_cast<float>(total);
      const std::vector<float>& g = workers_[w].grad;
      for (std::size_t k = begin; k < end; ++k) sum[k] += weight * g[k];
    }
    adam_.step(params_, sum, part, static_cast<unsigned>(workers_.size()));
  });
  adam_.finish_step();

  BatchLoss loss;
  for (const auto& w : workers_) {
    if (w.images == 0) continue;
    loss.squared_error += w.loss.squared_error * w.images / total;
    loss.kl += w.loss.kl * w.images / total;
  }
  return loss;
}

void VaeTrainer::reconstruction_errors(std::span<const unsigned char* const> frames, std::vector<double>& errors) {
  const int capacity = share_capacity();
  const std::size_t first_error = errors.size();
  errors.resize(first_error + frames.size());
  const std::size_t per_round = static_cast<std::size_t>(capacity) * workers_.size();
  for (std::size_t start = 0; start < frames.size(); start += per_round) {
    on_all_threads([&](unsigned w) {
      const std::size_t first = start + w * static_cast<std::size_t>(capacity);
      if (first >= frames.size()) return;
      const auto count = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(capacity), frames.size() - first));
      VaeNetwork<float> net(count, workers_[w].memory);
      net.load_images(frames.subspan(first, static_cast<std::size_t>(count)));
      net.forward(params_.data(), false);
      const float* x = net.input();
      const float* y = net.reconstruction();
      const std::size_t plane = kImageSize * kImageSize, images = static_cast<std::size_t>(count);
      for (std::size_t b = 0; b < images; ++b) {
        double sum = 0.0;
        for (std::size_t c = 0; c < kImageChannels; ++c)
          for (std::size_t p = 0; p < plane; ++p) {
            const std::size_t k = (c * images + b) * plane + p;
            const double d = static_cast<double>(y[k]) - static_cast<double>(x[k]);
            sum += d * d;
          }
        errors[first_error + first + b] = sum;
      }
    });
  }
}

}  // namespace erm::vae
