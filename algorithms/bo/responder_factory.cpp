#include "algorithms/bo/responder_factory.hpp"

#include <cmath>
#include <cstdlib>
#include <string_view>

#include "algorithms/bo/baseline_responders.hpp"

namespace erm::bo {

bool parse_held_action(const std::string& name, hal::Action& out) {
  constexpr std::string_view kHold = "hold:";
  if (!name.starts_with(kHold)) return false;
  const char* begin = name.c_str() + kHold.size();
  char* end = nullptr;
  const double a1 = std::strtod(begin, &end);
  if (end == begin || *end != ':') return false;
  const char* second = end + 1;
  const double a2 = std::strtod(second, &end);
  if (end == second || *end != '\0') return false;
  const auto in_unit = [](double v) { return std::isfinite(v) && v >= 0.0 && v <= 1.0; };
  if (!in_unit(a1) || !in_unit(a2)) return false;
  out = {a1, a2};
  return true;
}

bool apply_bo_variant(const std::string& name, ResponderConfig& config) {
  if (name == "bo-fixed") {
    config.fit_hyperparameters = false;
  } else if (name == "bo-zero" || name == "bo-centred") {
    config.fit_hyperparameters = false;
    config.gp.mean_kind = gp::MeanKind::fixed;
    config.gp.prior_mean = 0.0;
    config.centre_targets = name == "bo-centred";
  } else if (name == "bo-mse255") {
    config.error_scale = 65025.0 / 12288.0;  // detection::kMse255PerErrorUnit
  } else {
    return false;
  }
  return true;
}

std::unique_ptr<Responder> make_responder(const std::string& name, std::uint64_t seed,
                                          const ResponderConfig& bo_config) {
  ResponderConfig variant = bo_config;
  if (name == "bo" || apply_bo_variant(name, variant)) {
    ResponderConfig config = variant;
    config.seed = seed;
    auto responder = std::make_unique<GpUcbResponder>();
    if (responder->configure(config) != base::Status::ok) return nullptr;
    return responder;
  }
  if (name == "random") return std::make_unique<RandomResponder>(seed);
  if (name == "none") return std::make_unique<NoActionResponder>();
  if (name == "brake") return std::make_unique<FixedActionResponder>(hal::kSafeAction, "brake");
  if (hal::Action held; parse_held_action(name, held)) return std::make_unique<FixedActionResponder>(held, "hold");
  return nullptr;
}

}  // namespace erm::bo
