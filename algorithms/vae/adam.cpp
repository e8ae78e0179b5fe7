#include "algorithms/vae/adam.hpp"

#include <cmath>

namespace erm::vae {

Adam::Adam(std::size_t parameters, AdamConfig config) : config_(config), m_(parameters, 0.0f), v_(parameters, 0.0f) {}

void Adam::step(std::span<float> params, std::span<const float> grad, unsigned part, unsigned parts) noexcept {
  const double t = static_cast<double>(steps_ + 1);
  const auto step_size = static_cast<float>(config_.learning_rate / (1.0 - std::pow(config_.beta1, t)));
  const auto root_correction2 = static_cast<float>(std::sqrt(1.0 - std::pow(config_.beta2, t)));
  const auto b1 = static_cast<float>(config_.beta1), b2 = static_cast<float>(config_.beta2);
  const auto eps = static_cast<float>(config_.epsilon);
  const std::size_t n = params.size(), begin = n * part / parts, end = n * (part + 1) / parts;
  for (std::size_t k = begin; k < end; ++k) {
    const float g = grad[k];
    m_[k] = b1 * m_[k] + (1.0f - b1) * g;
    v_[k] = b2 * v_[k] + (1.0f - b2) * g * g;
    params[k] -= step_size * m_[k] / (std::sqrt(v_[k]) / root_correction2 + eps);
  }
}

}  // namespace erm::vae
