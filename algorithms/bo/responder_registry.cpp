#include "algorithms/bo/responder_registry.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdlib>

#include "algorithms/bo/baseline_responders.hpp"

namespace erm::bo {
namespace {

// The variants' changes to the configuration: each entry below names its own.
void fixed_kernel(ResponderConfig& c) noexcept { c.fit_hyperparameters = false; }
void first_campaign_gp(ResponderConfig& c) noexcept {
  c.fit_hyperparameters = false;
  c.gp.mean_kind = gp::MeanKind::fixed;
  c.gp.prior_mean = 0.0;
}
void first_campaign_centred(ResponderConfig& c) noexcept {
  first_campaign_gp(c);
  c.centre_targets = true;
}
void mse255_rates(ResponderConfig& c) noexcept { c.error_scale = 65025.0 / 12288.0; }  // detection::kMse255PerErrorUnit

std::unique_ptr<Responder> gp_ucb(ResponderConfig config, std::uint64_t seed) {
  config.seed = seed;
  auto responder = std::make_unique<GpUcbResponder>();
  if (responder->configure(config) != base::Status::ok) return nullptr;
  return responder;
}

std::unique_ptr<Responder> make_bo(std::uint64_t seed, const ResponderConfig& config, std::string_view,
                                   const ResponderContext*) {
  return gp_ucb(config, seed);
}

template <void (*Variant)(ResponderConfig&) noexcept>
std::unique_ptr<Responder> make_bo_variant(std::uint64_t seed, const ResponderConfig& config, std::string_view,
                                           const ResponderContext*) {
  ResponderConfig changed = config;
  Variant(changed);
  return gp_ucb(changed, seed);
}

std::unique_ptr<Responder> make_random(std::uint64_t seed, const ResponderConfig&, std::string_view,
                                       const ResponderContext*) {
  return std::make_unique<RandomResponder>(seed);
}

std::unique_ptr<Responder> make_none(std::uint64_t, const ResponderConfig&, std::string_view, const ResponderContext*) {
  return std::make_unique<NoActionResponder>();
}

std::unique_ptr<Responder> make_brake(std::uint64_t, const ResponderConfig&, std::string_view, const ResponderContext*) {
  return std::make_unique<FixedActionResponder>(hal::kSafeAction, "brake");
}

bool is_held_action(std::string_view name) noexcept {
  hal::Action unused;
  return parse_held_action(name, unused);
}

std::unique_ptr<Responder> make_hold(std::uint64_t, const ResponderConfig&, std::string_view name,
                                     const ResponderContext*) {
  hal::Action held;
  if (!parse_held_action(name, held)) return nullptr;
  return std::make_unique<FixedActionResponder>(held, "hold");
}

// The variants come right after bo, so that a list of names reads as the family it is.
//   bo-fixed    the kernel's hyperparameters fixed (length-scale 0.1, output scale 0.01)
//               instead of MAP-fitted at every step (D2's option, bo's default)
//   bo-zero     the first campaign's GP: zero prior mean, fixed hyperparameters
//   bo-centred  the first campaign's best variant: bo-zero with the penalised rates centred
//   bo-mse255   the rates in the first campaign's unit of e_t (D1's sensitivity: how much the
//               rates weigh against the age penalty)
// hold:A1:A2 maps which actions the method's objective favours (METHOD.md section 6).
constexpr std::array kEntries = {
    ResponderEntry{"bo", "GP-UCB, the method (METHOD.md section 5)", true, nullptr, make_bo, nullptr},
    ResponderEntry{"bo-fixed", "bo with the kernel not fitted (length-scale 0.1, output scale 0.01)", true, nullptr,
                   make_bo_variant<fixed_kernel>, fixed_kernel},
    ResponderEntry{"bo-zero", "the first campaign's GP: zero prior mean, kernel not fitted", true, nullptr,
                   make_bo_variant<first_campaign_gp>, first_campaign_gp},
    ResponderEntry{"bo-centred", "bo-zero with the penalised rates centred on their mean", true, nullptr,
                   make_bo_variant<first_campaign_centred>, first_campaign_centred},
    ResponderEntry{"bo-mse255", "bo with the rates in the first campaign's unit of e_t (MSE on 0-255)", true, nullptr,
                   make_bo_variant<mse255_rates>, mse255_rates},
    ResponderEntry{"random", "a uniformly random action at every step (the paper's baseline)", false, nullptr,
                   make_random, nullptr},
    ResponderEntry{"none", "no action: the policy keeps driving (the paper's baseline)", false, nullptr, make_none,
                   nullptr},
    ResponderEntry{"brake", "full brake with the wheels straight through the response", false, nullptr, make_brake,
                   nullptr},
    ResponderEntry{"hold:A1:A2", "one action held through the response, A1 and A2 in [0, 1] (a study of the objective)",
                   false, is_held_action, make_hold, nullptr},
};

constexpr ResponderRegistry kRegistry{kEntries};

}  // namespace

const ResponderEntry* ResponderRegistry::find(std::string_view name) const noexcept {
  for (const ResponderEntry& entry : entries_)
    if (entry.matches != nullptr ? entry.matches(name) : entry.name == name) return &entry;
  return nullptr;
}

std::unique_ptr<Responder> ResponderRegistry::make(std::string_view name, std::uint64_t seed,
                                                   const ResponderConfig& config,
                                                   const ResponderContext* context) const {
  const ResponderEntry* entry = find(name);
  return entry != nullptr ? entry->make(seed, config, name, context) : nullptr;
}

std::string ResponderRegistry::names(std::string_view separator) const {
  std::string out;
  for (const ResponderEntry& entry : entries_) {
    if (!out.empty()) out += separator;
    out += entry.name;
  }
  return out;
}

const ResponderRegistry& responder_registry() noexcept { return kRegistry; }

std::unique_ptr<Responder> make_responder(std::string_view name, std::uint64_t seed, const ResponderConfig& bo_config) {
  return kRegistry.make(name, seed, bo_config);
}

bool apply_bo_variant(std::string_view name, ResponderConfig& config) {
  const ResponderEntry* entry = kRegistry.find(name);
  if (entry == nullptr || entry->bo_variant == nullptr) return false;
  entry->bo_variant(config);
  return true;
}

bool parse_held_action(std::string_view name, hal::Action& out) noexcept {
  constexpr std::string_view kHold = "hold:";
  if (!name.starts_with(kHold)) return false;
  // strtod wants a terminated string; two numbers in [0, 1] need far fewer characters.
  const std::string_view values = name.substr(kHold.size());
  // Digits, signs, points and exponents only: strtod would skip whitespace ("hold:\n0:0"), and a
  // name with a newline in it breaks every line it is printed in.
  if (values.find_first_not_of("0123456789+-.eE:") != std::string_view::npos) return false;
  std::array<char, 64> text{};
  if (values.size() >= text.size()) return false;
  std::copy(values.begin(), values.end(), text.begin());
  const char* const terminator = text.data() + values.size();
  // ERANGE too: an underflow (hold:1e-400:0) is not the 0 strtod returns for it.
  char* end = nullptr;
  errno = 0;
  const double a1 = std::strtod(text.data(), &end);
  if (end == text.data() || *end != ':' || errno == ERANGE) return false;
  const char* second = end + 1;
  const double a2 = std::strtod(second, &end);
  if (end == second || end != terminator || errno == ERANGE) return false;  // a NUL inside the name is junk too
  const auto in_unit = [](double v) { return std::isfinite(v) && v >= 0.0 && v <= 1.0; };
  if (!in_unit(a1) || !in_unit(a2)) return false;
  out = {a1, a2};
  return true;
}

}  // namespace erm::bo
