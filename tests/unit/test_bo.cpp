#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <iostream>
#include <limits>
#include <random>
#include <vector>

#include "algorithms/bo/acquisition_maximiser.hpp"
#include "algorithms/bo/baseline_responders.hpp"
#include "algorithms/bo/error_rate.hpp"
#include "algorithms/bo/gp_ucb_responder.hpp"
#include "algorithms/bo/responder_registry.hpp"
#include "algorithms/bo/schedules.hpp"
#include "algorithms/gp/gp_tick_fit.hpp"
#include "tests/support/acquisition_reference.hpp"
#include "tests/support/alloc_counter.hpp"

using namespace erm::bo;
using erm::base::Status;

namespace {

const double kNan = std::numeric_limits<double>::quiet_NaN();

// Feeds errors to a fresh filter and returns the rates it reports after the first.
std::vector<double> rates_of(const SmoothingConfig& config, const std::vector<double>& errors) {
  ErrorRateFilter filter;
  REQUIRE(filter.configure(config) == Status::ok);
  std::vector<double> rates;
  for (double e : errors) {
    REQUIRE(filter.push(e) == Status::ok);
    if (filter.rate().ok()) rates.push_back(filter.rate().value());
  }
  return rates;
}

void require_close(const std::vector<double>& got, const std::vector<double>& want) {
  REQUIRE(got.size() == want.size());
  for (std::size_t k = 0; k < got.size(); ++k) {
    CAPTURE(k);
    REQUIRE(got[k] == Approx(want[k]).margin(1e-12));
  }
}

// A GP state as the responder builds it: n actions in the box, targets = a rate plus the age
// penalty of the point's age (the newest is 1 step old).
void random_response_state(ResponseGp& gp, std::mt19937_64& rng, std::size_t n) {
  std::uniform_real_distribution<double> box(0.0, 1.0);
  std::normal_distribution<double> rate(0.0, 2.0);
  const AgePenalty penalty;
  gp.clear();
  for (std::size_t j = 0; j < n; ++j) {
    REQUIRE(erm::base::usable(gp.add_point({box(rng), box(rng)}, rate(rng) + penalty(n - j))));
  }
}

// A synthetic closed loop: the error changes by rate_of(action, step) after each action.
template <class RateOf>
std::vector<ActionPoint> closed_loop(Responder& responder, RateOf rate_of, double noise_sd = 0.0,
                                     std::uint64_t seed = 1) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_sd > 0.0 ? noise_sd : 1.0);
  const std::vector<double> before(14, 30.0);
  responder.begin(before);
  double e = 30.0;
  std::vector<ActionPoint> actions;
  for (std::size_t i = 1; i <= 30; ++i) {
    const ResponseStep s = responder.step(e, {0.9, 0.5});
    REQUIRE(s.status == Status::ok);
    actions.push_back({s.action.a1, s.action.a2});
    e += rate_of(actions.back(), i) + (noise_sd > 0.0 ? noise_sd * noise(rng) : 0.0);
  }
  return actions;
}

double distance(const ActionPoint& a, const ActionPoint& b) { return std::hypot(a[0] - b[0], a[1] - b[1]); }

// The responder as it was before METHOD.md's decision D2: the GP's mean fixed at zero. The
// search tests below are about that variant: with a zero mean every action tried while the
// error rises (target > 0) looks worse than any untried one (mu = 0 there), and that is what
// makes the responder jump on until it finds falling errors. The default ML constant mean
// predicts the data's average for untried actions instead (see its own test below). Both on the
// fixed kernel these synthetic bowls were designed for (length-scale 0.1): the responder's
// default MAP fit ("bo-fixed" turns it off) has its own tests.
ResponderConfig fixed_kernel_config() {
  ResponderConfig config;
  config.fit_hyperparameters = false;
  return config;
}

ResponderConfig zero_mean_config() {
  ResponderConfig config = fixed_kernel_config();
  config.gp.mean_kind = erm::gp::MeanKind::fixed;
  config.gp.prior_mean = 0.0;
  return config;
}

}  // namespace

TEST_CASE("exploration schedule beta(t), t = 0..6, by hand") {
  // max(0, 0.07 - 0.0028 t^2): 0.07, 0.0672, 0.0588, 0.0448, 0.0252, then 0 from t = 5 on.
  const ExplorationSchedule beta;
  const double expected[] = {0.07, 0.0672, 0.0588, 0.0448, 0.0252, 0.0, 0.0};
  for (std::size_t t = 0; t < 7; ++t) {
    CAPTURE(t);
    REQUIRE(beta(t) == Approx(expected[t]).margin(1e-15));
  }
  REQUIRE(beta(29) == 0.0);
  ExplorationSchedule floored;
  floored.beta_k = 0.01;
  REQUIRE(floored(10) == 0.01);
  REQUIRE(validate(ExplorationSchedule{0.07, 0.0028, -0.1, nullptr}) == Status::invalid_argument);
}

TEST_CASE("age penalty q(tau) = 6.15 ln tau + 0.1, tau = 1..30, by hand") {
  // Computed independently (Python, math.log) to 15 significant digits.
  const double expected[30] = {
      0.1, 4.36285516044366, 6.85646557530888, 8.62571032088733, 9.99804316146972,
      11.1193207357525, 12.0673474166902, 12.888565481331, 13.6129311506178, 14.2608983219134,
      14.84705592771, 15.3821758961962, 15.8744385483885, 16.3302025771338, 16.7545087367786,
      17.1514206417747, 17.5242620659457, 17.8757863110614, 18.2082997218736, 18.523753482357,
      18.8238129919991, 19.1099110881536, 19.3832894279643, 19.6450310566399, 19.8960863229394,
      20.1372937088321, 20.3693967259266, 20.5930577375775, 20.8088693544168, 21.0173638972223};
  const AgePenalty q;
  for (std::size_t tau = 1; tau <= 30; ++tau) {
    CAPTURE(tau);
    REQUIRE(q(tau) == Approx(expected[tau - 1]).epsilon(1e-13));
  }
  AgePenalty custom;
  custom.custom = [](std::size_t tau) noexcept { return static_cast<double>(tau); };
  REQUIRE(custom(7) == 7.0);
}

TEST_CASE("error-rate from a known error series, for every filter, by hand") {
  const std::vector<double> e{30, 31, 33, 36, 40};
  // none: first differences.
  require_close(rates_of({Smoothing::none, 1, 0.5}, e), {1, 2, 3, 4});
  // moving average of 3 (of what there is at first): 30, 30.5, 31.333.., 33.333.., 36.333..
  require_close(rates_of({Smoothing::moving_average, 3, 0.5}, e), {0.5, 0.5 + 1.0 / 3.0, 2.0, 3.0});
  // exponential, alpha 0.5: 30, 30.5, 31.75, 33.875, 36.9375
  require_close(rates_of({Smoothing::exponential, 3, 0.5}, e), {0.5, 1.25, 2.125, 3.0625});
  // Savitzky-Golay, window 3: a moving average until 3 errors exist (30, 30.5), then the
  // quadratic through the last 3 points, which passes through them exactly: 33, 36, 40.
  require_close(rates_of({Smoothing::savitzky_golay, 3, 0.5}, e), {0.5, 2.5, 3.0, 4.0});
  // Savitzky-Golay smooths: window 5 on a line plus alternating noise recovers the slope 2.
  std::vector<double> noisy;
  for (int t = 0; t < 12; ++t) noisy.push_back(30.0 + 2.0 * t + (t % 2 == 0 ? 0.5 : -0.5));
  const auto sg = rates_of({Smoothing::savitzky_golay, 5, 0.5}, noisy);
  REQUIRE(std::abs(sg.back() - 2.0) < std::abs((noisy[11] - noisy[10]) - 2.0));
}

TEST_CASE("error-rate filter refuses non-finite errors and bad configurations") {
  ErrorRateFilter f;
  REQUIRE(f.rate().status() == Status::not_ready);
  REQUIRE(f.push(kNan) == Status::not_finite);
  REQUIRE(f.count() == 0);
  REQUIRE(f.configure({Smoothing::moving_average, 0, 0.5}) == Status::invalid_argument);
  REQUIRE(f.configure({Smoothing::savitzky_golay, 2, 0.5}) == Status::invalid_argument);
  REQUIRE(f.configure({Smoothing::exponential, 3, 0.0}) == Status::invalid_argument);
  REQUIRE(f.configure({Smoothing::exponential, 3, 1.5}) == Status::invalid_argument);
  REQUIRE(f.configure({Smoothing::moving_average, 33, 0.5}) == Status::invalid_argument);
}

TEST_CASE("responder: GP data are the applied actions with their penalised rates") {
  // Smoothing off, so the rates are plain differences: after actions a_1, a_2, a_3 with
  // errors 30 -> 32 -> 31 -> 35, at step 4 the GP holds (a_1, 2 + q(3)), (a_2, -1 + q(2)),
  // (a_3, 4 + q(1)).
  ResponderConfig config;
  config.smoothing = {Smoothing::none, 1, 0.5};
  GpUcbResponder r;
  REQUIRE(r.configure(config) == Status::ok);
  const std::vector<double> before{29.0, 30.0};
  r.begin(before);
  const double errors[] = {30.0, 32.0, 31.0, 35.0};
  std::vector<erm::hal::Action> applied;
  for (double e : errors) applied.push_back(r.step(e, {0.5, 0.5}).action);
  const AgePenalty q;
  REQUIRE(r.gp().size() == 3);
  const double rates[] = {2.0, -1.0, 4.0};
  for (std::size_t j = 0; j < 3; ++j) {
    CAPTURE(j);
    REQUIRE(r.gp().point(j)[0] == applied[j].a1);
    REQUIRE(r.gp().point(j)[1] == applied[j].a2);
    REQUIRE(r.gp().target(j) == Approx(rates[j] + q(3 - j)).margin(1e-12));
  }
  REQUIRE(r.trace().step == 4);
  REQUIRE(r.trace().points == 3);
  REQUIRE(r.trace().beta == Approx(0.0448));          // t = i - 1 = 3
  REQUIRE(r.trace().mean == r.gp().constant_mean());  // the ML constant of these targets
  REQUIRE(r.trace().mean != 0.0);
}

TEST_CASE("responder: error_scale multiplies the rates, not the age penalty (the D1 sensitivity)") {
  // The same errors as above in the first campaign's unit: rates x 65025/12288, q unchanged.
  ResponderConfig config;
  config.smoothing = {Smoothing::none, 1, 0.5};
  config.error_scale = 65025.0 / 12288.0;
  GpUcbResponder r;
  REQUIRE(r.configure(config) == Status::ok);
  r.begin(std::vector<double>{29.0, 30.0});
  for (double e : {30.0, 32.0, 31.0, 35.0}) (void)r.step(e, {0.5, 0.5});
  const AgePenalty q;
  const double rates[] = {2.0, -1.0, 4.0};
  for (std::size_t j = 0; j < 3; ++j)
    REQUIRE(r.gp().target(j) == Approx(config.error_scale * rates[j] + q(3 - j)).margin(1e-9));
  config.error_scale = 0.0;
  REQUIRE(r.configure(config) == Status::invalid_argument);
}

TEST_CASE("responder: the first action follows the configured policy") {
  ResponderConfig config;
  GpUcbResponder r;
  const std::vector<double> before(14, 30.0);

  config.first_action = FirstAction::neutral;
  REQUIRE(r.configure(config) == Status::ok);
  r.begin(before);
  auto s = r.step(30.0, {0.9, 0.2});
  REQUIRE(s.action.a1 == 0.5);
  REQUIRE(s.action.a2 == 0.5);

  config.first_action = FirstAction::policy;
  REQUIRE(r.configure(config) == Status::ok);
  r.begin(before);
  s = r.step(30.0, {0.9, 0.2});
  REQUIRE(s.action.a1 == 0.9);
  REQUIRE(s.action.a2 == 0.2);

  config.first_action = FirstAction::random;
  config.seed = 42;
  REQUIRE(r.configure(config) == Status::ok);
  r.begin(before);
  const auto first = r.step(30.0, {0.9, 0.2}).action;
  r.begin(before);
  const auto again = r.step(30.0, {0.9, 0.2}).action;
  REQUIRE(first.a1 == again.a1);  // reproducible per response
  REQUIRE(first.a2 == again.a2);
  config.seed = 43;
  REQUIRE(r.configure(config) == Status::ok);
  r.begin(before);
  REQUIRE(r.step(30.0, {0.9, 0.2}).action.a1 != first.a1);
}

TEST_CASE("responder: a NaN error gives the fallback action and the response goes on") {
  GpUcbResponder r;
  const std::vector<double> before(14, 30.0);
  r.begin(before);
  REQUIRE(r.step(30.0, {0.5, 0.5}).status == Status::ok);
  const auto bad = r.step(kNan, {0.5, 0.5});
  REQUIRE(bad.status == Status::not_finite);
  REQUIRE(bad.action.a1 == erm::hal::kSafeAction.a1);
  REQUIRE(bad.action.a2 == erm::hal::kSafeAction.a2);
  // The action before the NaN tick lost its rate; the fallback's is recorded at the next tick.
  const auto next = r.step(31.0, {0.5, 0.5});
  REQUIRE(next.status == Status::ok);
  REQUIRE(r.gp().size() == 1);
  REQUIRE(r.gp().point(0)[0] == erm::hal::kSafeAction.a1);
  for (int i = 0; i < 27; ++i) REQUIRE(r.step(31.0, {0.5, 0.5}).status == Status::ok);
  // Step 31 of a 30-step response: over, the policy's action passes.
  const auto over = r.step(31.0, {0.7, 0.1});
  REQUIRE(over.status == Status::capacity_exceeded);
  REQUIRE(over.action.a1 == 0.7);
}

TEST_CASE("responder: actions always lie in the box, and configuration is validated") {
  GpUcbResponder r;
  const auto actions = closed_loop(r, [](const ActionPoint& a, std::size_t) { return 50.0 * (a[0] - 0.5); });
  for (const auto& a : actions) {
    REQUIRE(a[0] >= 0.0);
    REQUIRE(a[0] <= 1.0);
    REQUIRE(a[1] >= 0.0);
    REQUIRE(a[1] <= 1.0);
  }
  ResponderConfig bad;
  bad.response_steps = 31;
  REQUIRE(std::string(validate(bad)) == "response_steps must be in [1, 30]");
  REQUIRE(r.configure(bad) == Status::invalid_argument);
  bad = {};
  bad.gp.kernel.length_scales[1] = -1.0;
  REQUIRE(std::string(validate(bad)).rfind("gp:", 0) == 0);
  bad = {};
  bad.maximiser.grid_points_per_axis = 1;
  REQUIRE(std::string(validate(bad)).rfind("maximiser:", 0) == 0);
  bad = {};
  bad.smoothing.window = 0;
  REQUIRE(std::string(validate(bad)).rfind("smoothing:", 0) == 0);
  REQUIRE(std::string(validate(ResponderConfig{})).empty());
}

TEST_CASE("responder: identical inputs give bit-identical actions") {
  GpUcbResponder a, b;
  auto rate = [](const ActionPoint& x, std::size_t) { return 3.0 * (x[0] - 0.3) * (x[0] - 0.3) - 0.5 + x[1]; };
  const auto first = closed_loop(a, rate, 0.3, 9);
  const auto second = closed_loop(b, rate, 0.3, 9);
  for (std::size_t i = 0; i < first.size(); ++i) {
    REQUIRE(first[i][0] == second[i][0]);
    REQUIRE(first[i][1] == second[i][1]);
  }
}

TEST_CASE("responder steps allocate nothing over whole responses") {
  GpUcbResponder r;
  std::vector<double> before(14, 30.0);
  std::mt19937_64 rng(2);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<double> errors(30 * 5);
  for (double& e : errors) e = 30.0 + noise(rng);
  {
    erm::test::AllocationScope positive_control;
    std::vector<double> copy = before;
    REQUIRE(positive_control.allocations() >= 1);
  }
  erm::test::AllocationScope scope;
  std::size_t k = 0;
  for (int response = 0; response < 5; ++response) {
    r.begin(before);
    for (int i = 0; i < 30; ++i) (void)r.step(errors[k++], {0.5, 0.5});
  }
  REQUIRE(scope.allocations() == 0);
}

TEST_CASE("responder, fitted hyperparameters: bounded, reset per response, allocation-free") {
  ResponderConfig config;
  config.fit_hyperparameters = true;
  REQUIRE(std::string(validate(config)).empty());
  GpUcbResponder r;
  REQUIRE(r.configure(config) == Status::ok);
  const auto configured = config.gp.kernel;
  const std::size_t max_evaluations = 2 + config.fit_iterations * (erm::gp::kTickFitMaxHalvings + 1);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<double> errors(30 * 3);
  for (double& e : errors) e = 30.0 + noise(rng);
  const std::vector<double> before(14, 30.0);
  std::size_t k = 0, fitted_steps = 0, bounded = 0, kernel_moved = 0, reset = 0;
  erm::test::AllocationScope scope;  // no Catch2 assertion inside: counted, checked after
  for (int response = 0; response < 3; ++response) {
    r.begin(before);
    const auto& kernel = r.gp().config().kernel;
    reset += kernel.length_scales == configured.length_scales && kernel.signal_variance == configured.signal_variance;
    for (int i = 0; i < 30; ++i) {
      (void)r.step(errors[k++], {0.5, 0.5});
      if (r.gp().size() < 2) continue;
      ++fitted_steps;
      bounded += r.trace().fit_evaluations <= max_evaluations;  // 0 where the warm start had converged
      kernel_moved += r.gp().config().kernel.signal_variance != configured.signal_variance;
    }
  }
  const std::uint64_t allocations = scope.allocations();
  REQUIRE(allocations == 0);
  {
    erm::test::AllocationScope positive_control;  // the counter does see heap use
    std::vector<double> copy = before;
    REQUIRE(positive_control.allocations() >= 1);
  }
  REQUIRE(reset == 3);
  REQUIRE(fitted_steps == 3 * 28);  // points from step 3 on
  REQUIRE(bounded == fitted_steps);
  REQUIRE(kernel_moved == fitted_steps);

  // Off ("bo-fixed"): no fit, the configured kernel throughout.
  ResponderConfig off;
  off.fit_hyperparameters = false;
  GpUcbResponder plain;
  REQUIRE(plain.configure(off) == Status::ok);
  plain.begin(before);
  for (int i = 0; i < 10; ++i) (void)plain.step(errors[static_cast<std::size_t>(i)], {0.5, 0.5});
  REQUIRE(plain.trace().fit_evaluations == 0);
  REQUIRE(plain.gp().config().kernel.signal_variance == configured.signal_variance);

  ResponderConfig bad = config;
  bad.fit_iterations = 0;
  REQUIRE(std::string(validate(bad)) == "fit_iterations must be in [1, 50]");
  bad.fit_iterations = 51;
  REQUIRE(r.configure(bad) == Status::invalid_argument);
}

TEST_CASE("acquisition maximiser finds the global maximum of random GP states") {
  // Against the best of a 201 x 201 grid polished by NLopt multi-start (tests/support). A miss:
  // the maximiser's value below the reference by more than 1e-6 of the acquisition's range.
#if defined(__SANITIZE_ADDRESS__)
  constexpr int kStates = 200;  // the sanitizer build is ~20x slower; the release run does 1,200
#else
  constexpr int kStates = 1200;
#endif
  ResponseGp gp;
  AcquisitionMaximiser maximiser;
  const ExplorationSchedule schedule;
  std::mt19937_64 rng(2024);
  std::uniform_int_distribution<std::size_t> points(1, 29);
  std::uniform_real_distribution<double> beta_range(0.0, 0.07);
  int misses = 0;
  double worst_shortfall = 0.0;
  for (int k = 0; k < kStates; ++k) {
    const std::size_t n = points(rng);
    random_response_state(gp, rng, n);
    // Two thirds with beta from the schedule at this step (t = n), one third with an
    // exploring beta at any n, the harder case for the scan.
    const double beta = k % 3 == 2 ? beta_range(rng) : schedule(n);
    UcbAcquisition acquisition(gp, beta);
    const AcquisitionMaximum ours = maximiser.maximise(acquisition);
    const erm::test::ReferenceMaximum ref = erm::test::reference_maximum(gp, beta);
    // The value the maximiser reports is the acquisition at the point it returns.
    REQUIRE(ours.value == Approx(erm::test::reference_ucb(gp, beta, ours.at)).margin(1e-12));
    const double shortfall = (ref.value - ours.value) / std::max(ref.range, 1e-300);
    worst_shortfall = std::max(worst_shortfall, shortfall);
    if (shortfall > 1e-6) ++misses;
  }
  CAPTURE(worst_shortfall);
  REQUIRE(misses == 0);
}

TEST_CASE("acquisition maximiser finds the global maximum of random GP states with the ML mean") {
  // As the test above, with the GP's constant mean at its ML value (the responder's default):
  // the scan adds that mean to every candidate, the refinement and the reference read it
  // through the posterior.
  constexpr int kStates = 300;
  ResponseGp gp;
  auto config = gp.config();
  config.mean_kind = erm::gp::MeanKind::ml_constant;
  REQUIRE(gp.configure(config) == Status::ok);
  AcquisitionMaximiser maximiser;
  const ExplorationSchedule schedule;
  std::mt19937_64 rng(2025);
  std::uniform_int_distribution<std::size_t> points(1, 29);
  std::uniform_real_distribution<double> beta_range(0.0, 0.07);
  int misses = 0;
  double worst_shortfall = 0.0;
  for (int k = 0; k < kStates; ++k) {
    const std::size_t n = points(rng);
    random_response_state(gp, rng, n);
    const double beta = k % 3 == 2 ? beta_range(rng) : schedule(n);
    UcbAcquisition acquisition(gp, beta);
    const AcquisitionMaximum ours = maximiser.maximise(acquisition);
    const erm::test::ReferenceMaximum ref = erm::test::reference_maximum(gp, beta);
    REQUIRE(ours.value == Approx(erm::test::reference_ucb(gp, beta, ours.at)).margin(1e-12));
    const double shortfall = (ref.value - ours.value) / std::max(ref.range, 1e-300);
    worst_shortfall = std::max(worst_shortfall, shortfall);
    if (shortfall > 1e-6) ++misses;
  }
  CAPTURE(worst_shortfall);
  REQUIRE(misses == 0);
}

TEST_CASE("acquisition maximiser: its kernel cache follows the GP from state to state") {
  // One maximiser reused across states that share a prefix of points (as consecutive steps
  // do), across a response restart, and across a kernel change must answer exactly as a fresh
  // maximiser does on each state.
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> box(0.0, 1.0);
  ResponseGp gp;
  AcquisitionMaximiser reused;
  for (int state = 0; state < 60; ++state) {
    if (state % 20 == 0) gp.clear();  // a new response
    if (state == 40) {
      auto config = gp.config();
      config.kernel.length_scales = {0.2, 0.15};
      REQUIRE(gp.configure(config) == Status::ok);
    }
    if (!gp.full()) REQUIRE(erm::base::usable(gp.add_point({box(rng), box(rng)}, 5.0 * box(rng) - 1.0)));
    UcbAcquisition a(gp, 0.0);
    const AcquisitionMaximum got = reused.maximise(a);
    AcquisitionMaximiser fresh;
    UcbAcquisition b(gp, 0.0);
    const AcquisitionMaximum want = fresh.maximise(b);
    CAPTURE(state);
    REQUIRE(got.at == want.at);
    REQUIRE(got.value == want.value);
  }
}

// The paper's responder is not a converging optimiser: the age penalty makes every old point
// look worse, so it keeps moving. What it must do is find the actions under which the error
// falls, and keep returning there. The synthetic objective: the error falls only within
// radius 0.3 of an optimum a*, e_dot(a) = |a - a*|^2 / 0.3^2 - 1, with noise sd 0.05.
namespace {

// a* for `seed`: uniform in [0.1, 0.9]^2 but outside the disc around the neutral first action.
ActionPoint bowl_optimum(std::uint64_t seed, double radius) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.1, 0.9);
  ActionPoint optimum;
  do optimum = {u(rng), u(rng)};
  while (distance(optimum, {0.5, 0.5}) < radius);
  return optimum;
}

double bowl_rate(const ActionPoint& a, const ActionPoint& optimum, double radius) {
  return distance(a, optimum) * distance(a, optimum) / (radius * radius) - 1.0;
}

}  // namespace

TEST_CASE("responder, zero mean: finds where a bowl-shaped error-rate falls") {
  // 40 seeds, a* uniform in [0.1, 0.9]^2 but outside the disc around the neutral first action.
  // Measured when written: first step inside the disc 2..12 (median 7), steps inside 4..9.
  // Required: inside by step 20 and at least 2 steps inside, in every seed.
  // The zero mean (zero_mean_config): the search this asks for is the zero mean's jumping
  // away. With the default ML mean the responder found the disc in 19 of these 40 seeds.
  constexpr double kRadius = 0.3;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    const ActionPoint optimum = bowl_optimum(seed, kRadius);
    auto bowl = [&](const ActionPoint& a, std::size_t) { return bowl_rate(a, optimum, kRadius); };
    GpUcbResponder r;
    REQUIRE(r.configure(zero_mean_config()) == Status::ok);
    const auto actions = closed_loop(r, bowl, 0.05, seed);
    std::size_t first_inside = 99, inside = 0;
    for (std::size_t i = 0; i < actions.size(); ++i) {
      if (distance(actions[i], optimum) < kRadius) {
        first_inside = std::min(first_inside, i + 1);
        ++inside;
      }
    }
    CAPTURE(seed, first_inside, inside);
    REQUIRE(first_inside <= 20);
    REQUIRE(inside >= 2);
  }
}

TEST_CASE("responder, centred targets: the GP holds the penalised rates minus their mean") {
  // As the test above with the variant on: at step 4 the targets are 2 + q(3), -1 + q(2),
  // 4 + q(1), each minus the mean of the three.
  ResponderConfig config;
  config.smoothing = {Smoothing::none, 1, 0.5};
  config.centre_targets = true;
  GpUcbResponder r;
  REQUIRE(r.configure(config) == Status::ok);
  const std::vector<double> before{29.0, 30.0};
  r.begin(before);
  for (double e : {30.0, 32.0, 31.0, 35.0}) (void)r.step(e, {0.5, 0.5});
  const AgePenalty q;
  const double penalised[] = {2.0 + q(3), -1.0 + q(2), 4.0 + q(1)};
  const double mean = (penalised[0] + penalised[1] + penalised[2]) / 3.0;
  REQUIRE(r.gp().size() == 3);
  for (std::size_t j = 0; j < 3; ++j) REQUIRE(r.gp().target(j) == Approx(penalised[j] - mean).margin(1e-12));
}

TEST_CASE("responder, centred targets: stays where the error falls instead of jumping away") {
  // The bowl of the test above (falling inside a disc of radius 0.3, rising outside), 40
  // seeds: steps inside the disc over the response, for the zero mean and the centred variant.
  // Measured when written: 238 and 365 of 1,200 steps; centred more in 19 seeds. Required: 1.3
  // times as many, and more in at least 15 seeds. Both arms on the zero mean: centring is the
  // remedy for that mean (with the ML constant mean it changes no action).
  constexpr double kRadius = 0.3;
  std::size_t inside_zero = 0, inside_centred = 0, seeds_centred_more = 0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    const ActionPoint optimum = bowl_optimum(seed, kRadius);
    auto bowl = [&](const ActionPoint& a, std::size_t) { return bowl_rate(a, optimum, kRadius); };
    std::size_t counts[2] = {0, 0};
    for (int centred = 0; centred < 2; ++centred) {
      ResponderConfig config = zero_mean_config();
      config.centre_targets = centred == 1;
      GpUcbResponder r;
      REQUIRE(r.configure(config) == Status::ok);
      for (const auto& a : closed_loop(r, bowl, 0.05, seed)) counts[centred] += distance(a, optimum) < kRadius ? 1 : 0;
    }
    inside_zero += counts[0];
    inside_centred += counts[1];
    seeds_centred_more += counts[1] > counts[0] ? 1 : 0;
  }
  std::cout << "steps inside the falling disc, 40 seeds x 30 steps: zero mean " << inside_zero << ", centred "
            << inside_centred << "; centred more in " << seeds_centred_more << " seeds\n";
  CHECK(static_cast<double>(inside_centred) >= 1.3 * static_cast<double>(inside_zero));
  CHECK(seeds_centred_more >= 15);
}

namespace {

// One bowl response as in closed_loop, recording at each decision with two or more GP points
// whether the action is within half a length-scale (0.05) of the best tried action: the GP
// point with the lowest penalised target at that step.
struct BowlResponse {
  std::vector<ActionPoint> actions;
  std::size_t decisions = 0;  // steps with >= 2 GP points
  std::size_t at_best_tried = 0;
};

BowlResponse bowl_response(const ResponderConfig& config, const ActionPoint& optimum, double radius,
                           std::uint64_t seed) {
  GpUcbResponder r;
  REQUIRE(r.configure(config) == Status::ok);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  r.begin(std::vector<double>(14, 30.0));
  double e = 30.0;
  BowlResponse out;
  for (std::size_t i = 1; i <= 30; ++i) {
    const ResponseStep s = r.step(e, {0.9, 0.5});
    REQUIRE(s.status == Status::ok);
    const ActionPoint a{s.action.a1, s.action.a2};
    out.actions.push_back(a);
    const ResponseGp& gp = r.gp();
    if (gp.size() >= 2) {
      std::size_t best = 0;
      for (std::size_t j = 1; j < gp.size(); ++j) best = gp.target(j) < gp.target(best) ? j : best;
      ++out.decisions;
      out.at_best_tried += distance(a, gp.point(best)) < 0.05 ? 1 : 0;
    }
    e += bowl_rate(a, optimum, radius) + 0.05 * noise(rng);
  }
  return out;
}

}  // namespace

TEST_CASE("responder, ML mean (the default): returns to the best tried action where the zero mean jumps away") {
  // METHOD.md section 8, D2. With the ML constant mean, untried actions are predicted at m, an
  // average of the penalised targets, and the best tried action (lowest target) lies below it:
  // the responder returns there. With the zero mean, every target above 0 lies above the
  // untried actions' mu = 0: it jumps away. The bowl of the tests above, 40 seeds.
  // Measured when written: at the best tried action in 1,110 of 1,120 decisions (ML) and 195
  // (zero); after its first step inside the disc, inside at 100 % of the remaining steps (ML)
  // and 25 % (zero). Required: >= 90 % and <= 30 % at the best tried; >= 90 % staying (ML).
  // The price, printed below: the ML mean found the disc in 19 of 40 seeds (zero: 40). When
  // the error rises everywhere it went, the newest action has the smallest age penalty and
  // stays the best tried, so the responder repeats it.
  REQUIRE(ResponderConfig{}.gp.mean_kind == erm::gp::MeanKind::ml_constant);
  constexpr double kRadius = 0.3;
  std::size_t decisions[2] = {0, 0}, at_best[2] = {0, 0}, found[2] = {0, 0}, inside[2] = {0, 0};
  std::size_t after_first[2] = {0, 0}, inside_after_first[2] = {0, 0};
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    const ActionPoint optimum = bowl_optimum(seed, kRadius);
    for (int ml = 0; ml < 2; ++ml) {
      const BowlResponse b = bowl_response(ml == 1 ? fixed_kernel_config() : zero_mean_config(), optimum, kRadius, seed);
      decisions[ml] += b.decisions;
      at_best[ml] += b.at_best_tried;
      bool entered = false;
      for (const ActionPoint& a : b.actions) {
        const bool in = distance(a, optimum) < kRadius;
        inside[ml] += in ? 1 : 0;
        if (in && !entered) ++found[ml];
        entered = entered || in;
        after_first[ml] += entered ? 1 : 0;
        inside_after_first[ml] += entered && in ? 1 : 0;
      }
    }
  }
  const auto share = [](std::size_t part, std::size_t whole) {
    return static_cast<double>(part) / static_cast<double>(std::max<std::size_t>(whole, 1));
  };
  std::cout << "bowl, 40 seeds: at the best tried action in " << at_best[1] << " of " << decisions[1]
            << " decisions (ML mean) and " << at_best[0] << " of " << decisions[0] << " (zero mean); found the disc in "
            << found[1] << " and " << found[0] << " seeds; steps inside " << inside[1] << " and " << inside[0]
            << "; inside after entering " << inside_after_first[1] << " of " << after_first[1] << " and "
            << inside_after_first[0] << " of " << after_first[0] << "\n";
  CHECK(share(at_best[1], decisions[1]) >= 0.9);
  CHECK(share(at_best[0], decisions[0]) <= 0.3);
  CHECK(share(inside_after_first[1], after_first[1]) >= 0.9);
}

TEST_CASE("responder, held actions: each decision is held and credited with the rate at its end") {
  // hold_ticks 3, smoothing off: decisions at steps 1, 4, 7 and held in between. At step 7
  // the GP holds (a_1, e_4 - e_3 + q(2)) and (a_4, e_7 - e_6 + q(1)): ages count decisions,
  // and beta is that of the third decision, t = 2.
  ResponderConfig config;
  config.smoothing = {Smoothing::none, 1, 0.5};
  config.hold_ticks = 3;
  GpUcbResponder r;
  REQUIRE(r.configure(config) == Status::ok);
  const std::vector<double> before{29.0, 30.0};
  r.begin(before);
  const double errors[] = {30.0, 33.0, 35.0, 36.0, 36.5, 36.0, 34.5};
  std::vector<erm::hal::Action> applied;
  for (double e : errors) applied.push_back(r.step(e, {0.5, 0.5}).action);
  for (std::size_t i : {1u, 2u, 4u, 5u}) {
    CAPTURE(i);
    REQUIRE(applied[i].a1 == applied[i - 1].a1);
    REQUIRE(applied[i].a2 == applied[i - 1].a2);
  }
  REQUIRE(!(applied[3].a1 == applied[0].a1 && applied[3].a2 == applied[0].a2));
  const AgePenalty q;
  REQUIRE(r.gp().size() == 2);
  REQUIRE(r.gp().point(0)[0] == applied[0].a1);
  REQUIRE(r.gp().point(1)[0] == applied[3].a1);
  REQUIRE(r.gp().target(0) == Approx(36.0 - 35.0 + q(2)).margin(1e-12));
  REQUIRE(r.gp().target(1) == Approx(34.5 - 36.0 + q(1)).margin(1e-12));
  REQUIRE(r.trace().beta == Approx(0.0588));  // t = 2
  ResponderConfig bad;
  bad.hold_ticks = 31;
  REQUIRE(r.configure(bad) == Status::invalid_argument);
  bad.hold_ticks = 0;
  REQUIRE(r.configure(bad) == Status::invalid_argument);
}

TEST_CASE("responder, held actions: a hold longer than the plant's lag credits each action with its own effect") {
  // A plant whose actions change the error only kLag ticks after they are applied (as the
  // vehicle's brake acts through its lag): e_(i+1) - e_i = bowl(a_(i - kLag)), no noise.
  // Holding 4 ticks, every GP point's rate is the bowl at that very action; with the
  // paper's one-tick credit (the positive control) most are an older action's. Both arms on
  // the zero mean: the control needs successive decisions to differ, which the zero mean's
  // jumping gives; the ML mean repeats its newest action while the error rises, and an older
  // action's rate is then that same action's (measured: 27 of 29 'own').
  constexpr std::size_t kLag = 3;
  const ActionPoint optimum{0.2, 0.7};
  auto bowl = [&](const ActionPoint& a) { return bowl_rate(a, optimum, 0.3); };
  for (std::size_t hold : {4u, 1u}) {
    ResponderConfig config = zero_mean_config();
    config.smoothing = {Smoothing::none, 1, 0.5};
    config.hold_ticks = hold;
    GpUcbResponder r;
    REQUIRE(r.configure(config) == Status::ok);
    r.begin(std::vector<double>(14, 30.0));
    double e = 30.0;
    std::vector<ActionPoint> actions;
    for (std::size_t i = 1; i <= 30; ++i) {
      const ResponseStep s = r.step(e, {0.9, 0.5});
      actions.push_back({s.action.a1, s.action.a2});
      e += bowl(actions.size() > kLag ? actions[actions.size() - 1 - kLag] : ActionPoint{0.9, 0.5});
    }
    // At the last decision, the i-th point (in order of recording) has age n - i decisions.
    const AgePenalty q;
    const std::size_t n = r.gp().size();
    std::size_t own = 0;
    for (std::size_t j = 0; j < n; ++j) {
      const double rate = r.gp().target(j) - q(n - j);
      own += std::abs(rate - bowl(r.gp().point(j))) < 1e-9 ? 1 : 0;
    }
    CAPTURE(hold, n, own);
    if (hold == 4) {
      REQUIRE(n == 7);  // decisions at steps 1, 5, .., 29; the last one's rate is not in yet
      REQUIRE(own == n);
    } else {
      REQUIRE(n == 29);
      REQUIRE(own < n / 2);
    }
  }
}

TEST_CASE("responder, zero mean: follows a drifting optimum") {
  // a*(i) moves from (0.1, 0.9) to (0.9, 0.1) over the 30 steps, across the first action.
  // Measured when written: 6 steps inside the moving disc in every seed. Required: at least 3.
  // The zero mean, as in the bowl test: following needs its jumping away. The default ML mean
  // was inside in no step of any seed: it stays at the corner it tried second.
  constexpr double kRadius = 0.3;
  auto optimum = [](std::size_t i) {
    const double t = static_cast<double>(i - 1) / 29.0;
    return ActionPoint{0.1 + 0.8 * t, 0.9 - 0.8 * t};
  };
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    auto drifting = [&](const ActionPoint& a, std::size_t i) {
      const double d = distance(a, optimum(i));
      return d * d / (kRadius * kRadius) - 1.0;
    };
    GpUcbResponder r;
    REQUIRE(r.configure(zero_mean_config()) == Status::ok);
    const auto actions = closed_loop(r, drifting, 0.05, seed);
    std::size_t inside = 0;
    for (std::size_t i = 0; i < actions.size(); ++i) inside += distance(actions[i], optimum(i + 1)) < kRadius ? 1 : 0;
    CAPTURE(seed, inside);
    REQUIRE(inside >= 3);
  }
}

TEST_CASE("baselines: random is uniform and seeded; no-action passes the policy through") {
  RandomResponder random(7);
  random.begin({});
  double sum1 = 0.0, sum2 = 0.0;
  std::vector<erm::hal::Action> first;
  for (int i = 0; i < 4000; ++i) {
    const auto s = random.step(30.0, {0.5, 0.5});
    REQUIRE(s.action.a1 >= 0.0);
    REQUIRE(s.action.a1 < 1.0);
    REQUIRE(s.action.a2 >= 0.0);
    REQUIRE(s.action.a2 < 1.0);
    sum1 += s.action.a1;
    sum2 += s.action.a2;
    if (i < 3) first.push_back(s.action);
  }
  // Mean of 4000 uniforms: standard error 0.0046; 5 of them is 0.023.
  REQUIRE(sum1 / 4000 == Approx(0.5).margin(0.023));
  REQUIRE(sum2 / 4000 == Approx(0.5).margin(0.023));
  random.begin({});
  REQUIRE(random.step(30.0, {}).action.a1 == first[0].a1);  // restarts from the seed

  NoActionResponder none;
  none.begin({});
  const auto s = none.step(30.0, {0.8, 0.3});
  REQUIRE(s.action.a1 == 0.8);
  REQUIRE(s.action.a2 == 0.3);
  REQUIRE(none.step(kNan, {1.4, 0.3}).status == Status::not_finite);
  REQUIRE(none.step(30.0, {1.4, 0.3}).action.a1 == 1.0);  // clamped
}

TEST_CASE("responders by name: brake and hold:A1:A2 hold their action; malformed names are refused") {
  const auto action_of = [](const std::string& name) {
    auto responder = erm::bo::make_responder(name, 1);
    REQUIRE(responder);
    responder->begin({});
    (void)responder->step(30.0, {0.9, 0.9});
    return responder->step(45.0, {0.9, 0.9}).action;  // the second step: still the same action
  };
  const auto brake = action_of("brake");
  CHECK(brake.a1 == 0.0);
  CHECK(brake.a2 == 0.5);
  const auto held = action_of("hold:0.25:1");
  CHECK(held.a1 == 0.25);
  CHECK(held.a2 == 1.0);
  for (const char* bad : {"hold:", "hold:0.5", "hold:0.5:", "hold:0.5:1.5", "hold:-0.1:0.5", "hold:0.5:0.5x",
                          "hold:nan:0.5", "hold:0.5,0.5", "halt", "hold:1e-400:0.5", "hold:0.5:1e-400",  // underflow: ERANGE, not 0
                          "hold:\n0:0", "hold: 0.5:0.5", "hold:0.5:\t1"})                                // whitespace (found by fuzz_ecu_config)
    CHECK_FALSE(erm::bo::make_responder(bad, 1));
}

TEST_CASE("the registry: every name once, patterns by their instances, the rest refused") {
  const erm::bo::ResponderRegistry& registry = erm::bo::responder_registry();
  CHECK(registry.names() == "bo, bo-fixed, bo-zero, bo-centred, bo-mse255, random, none, brake, hold:A1:A2");
  CHECK(registry.names("|").find("bo|bo-fixed|") == 0);
  for (const auto& entry : registry.entries()) {
    if (entry.matches != nullptr) continue;
    INFO(entry.name);
    CHECK(registry.find(entry.name) == &entry);
    CHECK(registry.make(entry.name, 1) != nullptr);
    CHECK(entry.reads_error == entry.name.starts_with("bo"));  // the GP-UCB family alone reads e_t
  }
  const auto* hold = registry.find("hold:0:1");
  REQUIRE(hold != nullptr);
  CHECK(hold->name == "hold:A1:A2");
  CHECK(registry.find("hold:A1:A2") == nullptr);  // the pattern is not one of its instances
  CHECK(registry.find(std::string_view("hold:0:1\0x", 10)) == nullptr);
  for (const char* unknown : {"", "BO", "bo ", "swerve", "fly"}) CHECK(registry.find(unknown) == nullptr);
  // An invalid GP-UCB configuration: the name is known, the responder cannot be made.
  erm::bo::ResponderConfig invalid;
  invalid.fit_iterations = 0;
  CHECK(registry.make("bo-zero", 1, invalid) == nullptr);
}

TEST_CASE("factory: each bo variant changes exactly its own field of the configuration") {
  using erm::bo::ResponderConfig;
  const ResponderConfig base;
  const auto variant = [&](const char* name) {
    ResponderConfig c = base;
    REQUIRE(erm::bo::apply_bo_variant(name, c));
    REQUIRE(erm::bo::make_responder(name, 1) != nullptr);
    return c;
  };
  CHECK(base.fit_hyperparameters);  // D2's option is bo's default
  const ResponderConfig fixed = variant("bo-fixed");
  CHECK_FALSE(fixed.fit_hyperparameters);
  CHECK(fixed.gp.mean_kind == base.gp.mean_kind);
  const ResponderConfig zero = variant("bo-zero");
  CHECK(zero.gp.mean_kind == erm::gp::MeanKind::fixed);
  CHECK(zero.gp.prior_mean == 0.0);
  CHECK_FALSE(zero.centre_targets);
  CHECK_FALSE(zero.fit_hyperparameters);
  const ResponderConfig centred = variant("bo-centred");
  CHECK(centred.gp.mean_kind == erm::gp::MeanKind::fixed);
  CHECK(centred.centre_targets);
  CHECK_FALSE(centred.fit_hyperparameters);
  const ResponderConfig mse = variant("bo-mse255");
  CHECK(mse.error_scale == Approx(65025.0 / 12288.0));
  CHECK(mse.gp.mean_kind == erm::gp::MeanKind::ml_constant);  // the decided defaults stay
  CHECK(mse.fit_hyperparameters);
  ResponderConfig untouched = base;
  for (const char* other : {"bo", "random", "bo-", "bo-zeroes", "none"}) CHECK_FALSE(erm::bo::apply_bo_variant(other, untouched));
  CHECK(untouched.gp.mean_kind == base.gp.mean_kind);
}
