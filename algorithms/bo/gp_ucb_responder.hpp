#pragma once
// The paper's response generator (METHOD.md section 5): one step of Bayesian optimisation per
// tick. At step i the GP holds the actions a_1 .. a_(i-1) of this response with the penalised
// error-rates that followed them, e^_j = e_dot_j + q(i - j); the action a_i maximises
// UCB(a) = -mu(a) + sqrt(beta(i - 1) sigma^2(a)) on [0, 1]^2.
//
// Tick path: everything inline, no heap, no exceptions; a step is O(n^2) for the GP plus the
// maximiser's fixed budget.
//
// Bad input: a non-finite error gives status not_finite and the fallback action (full brake,
// wheels straight). That tick's error is not stored, and the action applied before it gets no
// rate (its outcome is unknown); the fallback action's rate is measured at the next finite
// error against the last finite one.

#include <cstdint>

#include "algorithms/bo/acquisition_maximiser.hpp"
#include "algorithms/bo/error_rate.hpp"
#include "algorithms/bo/responder.hpp"
#include "algorithms/bo/schedules.hpp"
#include "algorithms/gp/gp_config.hpp"
#include "hal/base/fixed_vector.hpp"
#include "hal/base/split_mix.hpp"

namespace erm::bo {

// The acquisition is flat before any data: what to do at the first step.
enum class FirstAction : std::uint8_t {
  policy,   // the policy's action at the trigger
  neutral,  // [0.5, 0.5]: coast, wheels straight
  random,   // uniform on [0, 1]^2 from `seed`
};

const char* to_string(FirstAction first_action) noexcept;

// The response GP: METHOD.md's Matern 5/2, prior variance 0.01, noise 0.01, BoTorch's constant
// mean at its maximum-likelihood value (0 with no data; METHOD.md section 8, D2, decided: the
// paper's BoTorch 0.2.1 models carry a ConstantMean), and a fixed length-scale of 0.1 in both
// action components. The zero mean stays selectable: gp.mean_kind = fixed, gp.prior_mean = 0.
// Length-scale provisional, from synthetic responses (tests/unit/test_bo.cpp, chosen under
// the zero mean): with the paper's age penalty every old point is repelling, and with 0.3 or
// 0.2 the responder failed to find a falling-error region of radius 0.2 in some of 40 seeded
// bowls, with 0.1 in none. The closed-loop experiments (issue 7) settle it. Under the ML mean
// the untried actions are predicted at the targets' average, so while the error rises the
// newest action (smallest age penalty) stays the best tried and is repeated (test_bo.cpp).
gp::GpConfig<2> default_response_gp() noexcept;

struct ResponderConfig {
  std::size_t response_steps = kMaxResponseSteps;  // N
  SmoothingConfig smoothing{};
  AgePenalty age_penalty{};
  ExplorationSchedule exploration{};
  // Provisional default: neutral needs no policy and no seed, and neither speeds up nor
  // steers into the obstacle; the closed-loop experiments (issue 7) settle it.
  FirstAction first_action = FirstAction::neutral;
  std::uint64_t seed = 1;
  gp::GpConfig<2> gp = default_response_gp();
  MaximiserConfig maximiser{};
  // A variant beyond METHOD.md, off by default: the penalised rates are centred on their mean
  // before the GP sees them (a constant prior mean at the data's mean, BoTorch's Standardize
  // habit without the scaling). With the zero mean every rate tried looks worse than untried
  // actions while the error rises, so each step jumps away; centred, untried actions look
  // average and the best recent action is worth returning to. It was the remedy for the zero
  // mean and matters only with gp.mean_kind = fixed: the ML constant mean (the default) moves
  // with the targets, so centring them shifts its posterior by a constant, and the actions
  // differ only where rounding breaks a near-tie.
  bool centre_targets = false;
  // A variant beyond METHOD.md, 1 (off) by default: each chosen action is applied for
  // hold_ticks ticks, and the rate credited to it is the one-tick rate at the end of its hold.
  // One tick is the paper's: the rate of the very next tick. On a plant whose brake and
  // steering act through lags of a few ticks, that rate mostly shows the earlier actions; at
  // the end of a hold longer than the lag, it shows the held action's own effect. Ages (the
  // penalty's tau) and the exploration schedule's t count decisions, so hold_ticks = 1 is the
  // paper's responder exactly.
  std::size_t hold_ticks = 1;
  // The option of METHOD.md section 8 (D2), on by default since it won in both tests of the
  // second campaign (docs/report/campaign.md; off: the fixed length-scale above, "bo-fixed"):
  // before each decision with at least
  // two GP points, the kernel's length-scales and signal variance are MAP-fitted with
  // BoTorch's priors, Gamma(3, 6) and Gamma(2, 0.15) (gp_fit_options.hpp), by at most
  // fit_iterations bounded quasi-Newton steps on the tick path (gp_tick_fit.hpp), warm-started
  // from the previous decision's fit; each response starts again from gp's hyperparameters.
  // The noise stays fixed, the mean as configured. One point says nothing about the kernel
  // (with the ML mean its residual is 0), hence the two.
  bool fit_hyperparameters = true;
  std::size_t fit_iterations = 8;  // in [1, 50]
  // A sensitivity of D1, 1 by default: e_t is multiplied by this before the rates are taken.
  // The age penalty q(tau) is in absolute units, so the unit of e_t sets how much the rates
  // weigh against it; 65025 / 12288 (detection::kMse255PerErrorUnit) is the first campaign's
  // unit, the mean squared error on 0-255.
  double error_scale = 1.0;
};

// One line per field, so a bad configuration is reported by name; "" if valid.
const char* validate(const ResponderConfig& config) noexcept;

// What the last step did, for telemetry and benchmarks.
struct ResponderTrace {
  std::size_t step = 0;    // i of the last step (0 before the first)
  std::size_t points = 0;  // GP points used for it
  double beta = 0.0;
  double mean = 0.0;                // the GP's constant mean at the step (ML or fixed)
  double last_rate = 0.0;           // e_dot of the previous action (0 if none yet)
  double acquisition = 0.0;         // UCB at the chosen action (0 at a data-free step)
  std::size_t evaluations = 0;      // posterior-with-gradient evaluations the maximiser spent
  std::size_t fit_evaluations = 0;  // GP refactors the hyperparameter fit spent (0: no fit)
};

class GpUcbResponder final : public Responder {
 public:
  GpUcbResponder() noexcept;

  // invalid_argument (nothing changed) unless validate(config) is "".
  base::Status configure(const ResponderConfig& config) noexcept;
  const ResponderConfig& config() const noexcept { return config_; }

  const char* name() const noexcept override { return "bo"; }
  void begin(std::span<const double> errors_before) noexcept override;
  // Steps beyond N return capacity_exceeded and the policy's action: the response is over.
  ResponseStep step(double error, hal::Action policy_action) noexcept override;

  const ResponderTrace& trace() const noexcept { return trace_; }
  const ResponseGp& gp() const noexcept { return gp_; }

 private:
  hal::Action first_action(hal::Action policy_action) noexcept;
  base::Status record_rate() noexcept;
  std::size_t decisions_between(std::size_t from_step, std::size_t to_step) const noexcept;

  ResponderConfig config_{};
  ErrorRateFilter filter_;
  ResponseGp gp_;
  AcquisitionMaximiser maximiser_;
  base::SplitMix64 rng_{1};
  base::FixedVector<double, kMaxResponseSteps> rates_;            // e_dot_j, j = 1 .. n
  base::FixedVector<std::size_t, kMaxResponseSteps> rate_steps_;  // the step j each rate belongs to
  base::FixedVector<double, kMaxResponseSteps> targets_;          // scratch: penalised rates
  std::size_t step_ = 0;
  bool pending_ = false;  // an action was applied and awaits its rate
  hal::Action pending_action_{};
  std::size_t pending_step_ = 0;  // the step j at which pending_action_ was applied
  ResponderTrace trace_{};
};

}  // namespace erm::bo
