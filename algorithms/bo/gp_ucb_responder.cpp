#include "algorithms/bo/gp_ucb_responder.hpp"

#include <cmath>

#include "algorithms/gp/gp_tick_fit.hpp"

namespace erm::bo {

const char* to_string(FirstAction first_action) noexcept {
  switch (first_action) {
    case FirstAction::policy: return "policy";
    case FirstAction::neutral: return "neutral";
    case FirstAction::random: return "random";
  }
  return "unknown";
}

gp::GpConfig<2> default_response_gp() noexcept {
  gp::GpConfig<2> config;
  config.kernel.length_scales = {0.1, 0.1};
  config.mean_kind = gp::MeanKind::ml_constant;
  return config;
}

const char* validate(const ResponderConfig& c) noexcept {
  if (c.response_steps < 1 || c.response_steps > kMaxResponseSteps) return "response_steps must be in [1, 30]";
  if (validate(c.smoothing) != base::Status::ok) return "smoothing: invalid kind, window or alpha";
  if (validate(c.age_penalty) != base::Status::ok) return "age_penalty: parameters must be finite";
  if (validate(c.exploration) != base::Status::ok) return "exploration: parameters must be finite, beta_k >= 0";
  if (gp::validate(c.gp) != base::Status::ok) return "gp: variances and length-scales must be finite and > 0, kernel and mean kinds known";
  if (validate(c.maximiser) != base::Status::ok) return "maximiser: grid, starts or iterations out of range";
  if (c.hold_ticks < 1 || c.hold_ticks > c.response_steps) return "hold_ticks must be in [1, response_steps]";
  if (c.fit_iterations < 1 || c.fit_iterations > 50) return "fit_iterations must be in [1, 50]";
  if (!(std::isfinite(c.error_scale) && c.error_scale > 0.0)) return "error_scale must be finite and > 0";
  switch (c.first_action) {
    case FirstAction::policy:
    case FirstAction::neutral:
    case FirstAction::random: break;
    default: return "first_action: unknown";
  }
  return "";
}

GpUcbResponder::GpUcbResponder() noexcept { (void)configure(ResponderConfig{}); }

base::Status GpUcbResponder::configure(const ResponderConfig& config) noexcept {
  if (*validate(config) != '\0') return base::Status::invalid_argument;
  config_ = config;
  (void)filter_.configure(config.smoothing);
  (void)gp_.configure(config.gp);
  (void)maximiser_.configure(config.maximiser);
  begin({});
  return base::Status::ok;
}

void GpUcbResponder::begin(std::span<const double> errors_before) noexcept {
  filter_.reset();
  for (const double e : errors_before) (void)filter_.push(e * config_.error_scale);  // non-finite ones are skipped
  gp_.clear();
  (void)gp_.configure(config_.gp);  // no points: cheap; undoes the last response's fit
  rates_.clear();
  rate_steps_.clear();
  step_ = 0;
  pending_ = false;
  rng_ = base::SplitMix64(config_.seed);
  trace_ = {};
}

hal::Action GpUcbResponder::first_action(hal::Action policy_action) noexcept {
  switch (config_.first_action) {
    case FirstAction::policy: return policy_action;
    case FirstAction::random: {
      const double a1 = rng_.uniform();
      return {a1, rng_.uniform()};
    }
    case FirstAction::neutral: break;
  }
  return hal::kNeutralAction;
}

// Decisions from one step to a later one: the steps between them in holds, rounded up (a
// non-finite error cuts a hold short). With hold_ticks = 1, the steps themselves.
std::size_t GpUcbResponder::decisions_between(std::size_t from_step, std::size_t to_step) const noexcept {
  return (to_step - from_step + config_.hold_ticks - 1) / config_.hold_ticks;
}

// The rate that followed the pending action becomes a GP point. Without two errors in the
// history (a response begun with none) there is no rate yet, and the action is not recorded.
base::Status GpUcbResponder::record_rate() noexcept {
  pending_ = false;
  const auto rate = filter_.rate();
  if (!rate.ok()) return rate.status();
  const ActionPoint a{pending_action_.a1, pending_action_.a2};
  const base::Status status = gp_.add_point(a, rate.value() + config_.age_penalty(1));
  if (!base::usable(status)) return status;
  (void)rates_.try_push_back(rate.value());  // GP capacity == N bounds both: cannot fail
  (void)rate_steps_.try_push_back(pending_step_);
  trace_.last_rate = rate.value();
  return base::Status::ok;
}

ResponseStep GpUcbResponder::step(double error, hal::Action policy_action) noexcept {
  if (step_ >= config_.response_steps) return {hal::sanitize(policy_action), base::Status::capacity_exceeded};
  const std::size_t i = ++step_;
  trace_.step = i;

  if (filter_.push(error * config_.error_scale) != base::Status::ok) {
    pending_ = true;
    pending_action_ = hal::kSafeAction;
    pending_step_ = i;
    return kNotFiniteStep;
  }
  if (pending_ && i - pending_step_ < config_.hold_ticks) {  // the hold goes on: no decision
    trace_.evaluations = 0;
    trace_.fit_evaluations = 0;
    return {pending_action_, base::Status::ok};
  }
  if (pending_) (void)record_rate();

  // Every stored rate ages by one decision: re-target all of them (the factor is unchanged).
  targets_.clear();
  for (std::size_t j = 0; j < rates_.size(); ++j) {
    (void)targets_.try_push_back(rates_[j] + config_.age_penalty(decisions_between(rate_steps_[j], i)));
  }
  if (config_.centre_targets && !targets_.empty()) {
    double mean = 0.0;
    for (const double t : targets_) mean += t;
    mean /= static_cast<double>(targets_.size());
    for (double& t : targets_) t -= mean;
  }
  (void)gp_.set_targets(std::span<const double>(targets_.data(), targets_.size()));
  trace_.fit_evaluations = 0;
  if (config_.fit_hyperparameters && gp_.size() >= 2) {
    trace_.fit_evaluations = gp::tick_map_fit(gp_, gp::FitOptions{}, config_.fit_iterations).evaluations;
  }

  hal::Action action;
  trace_.points = gp_.size();
  trace_.mean = gp_.constant_mean();
  trace_.beta = config_.exploration((i - 1) / config_.hold_ticks);
  if (gp_.empty()) {
    action = first_action(policy_action);
    trace_.acquisition = 0.0;
    trace_.evaluations = 0;
  } else {
    UcbAcquisition acquisition(gp_, trace_.beta);
    const AcquisitionMaximum best = maximiser_.maximise(acquisition);
    action = {best.at[0], best.at[1]};
    trace_.acquisition = best.value;
    trace_.evaluations = best.evaluations;
  }
  action = hal::sanitize(action);
  pending_ = true;
  pending_action_ = action;
  pending_step_ = i;
  return {action, base::Status::ok};
}

}  // namespace erm::bo
