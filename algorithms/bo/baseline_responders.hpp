#pragma once
// The paper's baselines (METHOD.md section 7), behind the same interface as GP-UCB:
// a uniformly random action at every step, and no action (the policy keeps driving); and one
// action held at every step: full brake with the wheels straight (the simplest honest
// heuristic), or any other (to map which actions the method's objective favours).
//
// The error steers none of them, yet a non-finite one is refused as GP-UCB refuses it:
// kNotFiniteStep (responder.hpp).

#include <cstdint>

#include "algorithms/bo/responder.hpp"
#include "hal/base/split_mix.hpp"

namespace erm::bo {

class RandomResponder final : public Responder {
 public:
  explicit RandomResponder(std::uint64_t seed = 1) noexcept : seed_(seed), rng_(seed) {}
  const char* name() const noexcept override { return "random"; }
  // The sequence restarts from the seed at every response: a response is reproducible alone.
  void begin(std::span<const double>) noexcept override { rng_ = base::SplitMix64(seed_); }
  ResponseStep step(double error, hal::Action policy_action) noexcept override;

 private:
  std::uint64_t seed_;
  base::SplitMix64 rng_;
};

class FixedActionResponder final : public Responder {
 public:
  // `name` must outlive the responder (a string literal).
  FixedActionResponder(hal::Action action, const char* name) noexcept : action_(hal::sanitize(action)), name_(name) {}
  const char* name() const noexcept override { return name_; }
  void begin(std::span<const double>) noexcept override {}
  ResponseStep step(double error, hal::Action policy_action) noexcept override;

 private:
  hal::Action action_;
  const char* name_;
};

class NoActionResponder final : public Responder {
 public:
  const char* name() const noexcept override { return "none"; }
  void begin(std::span<const double>) noexcept override {}
  ResponseStep step(double error, hal::Action policy_action) noexcept override;
};

}  // namespace erm::bo
