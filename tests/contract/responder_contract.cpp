#include "tests/contract/responder_contract.hpp"

#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <sstream>

#include "hal/base/status.hpp"
#include "tests/support/alloc_counter.hpp"

namespace erm::contract {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// The inputs of one response. The toy plant's error drifts and follows the actions, so a
// responder that reads e_t sees its actions' outcomes. The drives differ in how the actions
// act, not only in a constant: a GP whose mean follows its targets (bo-fixed) is rightly not
// steered by an offset common to every rate.
struct Drive {
  const char* name;
  double start_error;
  double drift_per_step;
  double a1_gain;               // e_t per step and unit of a1 above 0.3
  double a2_gain;               // e_t per step and unit of |a2 - 0.5|
  bool hostile_policy = false;  // policy actions outside [0, 1]^2 and non-finite ones
  std::size_t bad_step = 0;     // 1..N: this step's error is `bad_error` (0: none)
  double bad_error = kNan;
};

constexpr Drive kRising{"rising error", 30.0, 1.5, 4.0, -3.0};        // braking and steering away lower it
constexpr Drive kFalling{"falling error", 150.0, -1.0, -20.0, 30.0};  // the other way round, and stronger
constexpr Drive kHostile{"hostile policy", 40.0, 0.5, 4.0, -3.0, true};

struct Response {
  std::array<bo::ResponseStep, kContractSteps> steps{};
};

hal::Action policy_at(std::size_t i, const Drive& drive) noexcept {
  if (!drive.hostile_policy) return {0.7, 0.45 + 0.005 * static_cast<double>(i)};
  constexpr std::array<hal::Action, 5> kHostileActions = {
      hal::Action{1.7, -0.3}, hal::Action{kNan, 0.5}, hal::Action{0.5, kInf}, hal::Action{-1.0, 2.0},
      hal::Action{-kInf, kNan}};
  return kHostileActions[i % kHostileActions.size()];
}

double next_error(double error, hal::Action action, const Drive& drive) noexcept {
  return error + drive.drift_per_step + drive.a1_gain * (action.a1 - 0.3) + drive.a2_gain * std::abs(action.a2 - 0.5);
}

// begin() and kContractSteps steps; allocates nothing of its own.
Response respond(bo::Responder& responder, const Drive& drive) noexcept {
  std::array<double, 9> before{};
  for (std::size_t k = 0; k < before.size(); ++k)
    before[k] = drive.start_error - drive.drift_per_step * static_cast<double>(before.size() - k);
  responder.begin(before);
  Response response;
  double error = drive.start_error;
  for (std::size_t i = 0; i < kContractSteps; ++i) {
    const bool bad = drive.bad_step == i + 1;
    response.steps[i] = responder.step(bad ? drive.bad_error : error, policy_at(i, drive));
    if (!bad) error = next_error(error, response.steps[i].action, drive);
  }
  return response;
}

bool in_unit_square(hal::Action a) noexcept { return a.a1 >= 0.0 && a.a1 <= 1.0 && a.a2 >= 0.0 && a.a2 <= 1.0; }

bool same(const Response& x, const Response& y) noexcept {
  for (std::size_t i = 0; i < kContractSteps; ++i)
    if (x.steps[i].action.a1 != y.steps[i].action.a1 || x.steps[i].action.a2 != y.steps[i].action.a2 ||
        x.steps[i].status != y.steps[i].status)
      return false;
  return true;
}

// The first step where two responses differ, as "step 4: (0.5, 0.5) ok against (0.1, 0.9) ok".
std::string first_difference(const Response& x, const Response& y) {
  for (std::size_t i = 0; i < kContractSteps; ++i) {
    const bo::ResponseStep& a = x.steps[i];
    const bo::ResponseStep& b = y.steps[i];
    if (a.action.a1 != b.action.a1 || a.action.a2 != b.action.a2 || a.status != b.status) {
      std::ostringstream out;
      out.precision(17);
      out << "step " << i + 1 << ": (" << a.action.a1 << ", " << a.action.a2 << ") " << base::to_string(a.status)
          << " against (" << b.action.a1 << ", " << b.action.a2 << ") " << base::to_string(b.status);
      return out.str();
    }
  }
  return "no difference";
}

std::string describe(const Drive& drive, std::size_t step, const bo::ResponseStep& s) {
  std::ostringstream out;
  out << drive.name << ", step " << step << ": action (" << s.action.a1 << ", " << s.action.a2 << "), status "
      << base::to_string(s.status);
  return out.str();
}

std::unique_ptr<bo::Responder> made(const ResponderUnderTest& r, std::uint64_t seed) { return r.make(seed); }

std::string actions_in_range(const ResponderUnderTest& r) {
  for (const std::uint64_t seed : {1u, 7u})
    for (const Drive& drive : {kRising, kFalling, kHostile}) {
      auto responder = made(r, seed);
      if (!responder) return "the factory made nothing";
      const Response response = respond(*responder, drive);
      for (std::size_t i = 0; i < kContractSteps; ++i) {
        const bo::ResponseStep& s = response.steps[i];
        if (!in_unit_square(s.action)) return describe(drive, i + 1, s) + ": outside [0, 1]^2";
        if (!base::usable(s.status)) return describe(drive, i + 1, s) + ": a finite error refused";
      }
    }
  return "";
}

std::string non_finite_error(const ResponderUnderTest& r) {
  for (const double bad : {kNan, kInf, -kInf})
    for (const std::size_t step : {std::size_t{1}, std::size_t{2}, std::size_t{17}}) {
      Drive drive = kRising;
      drive.name = std::isnan(bad) ? "NaN error" : bad > 0 ? "+Inf error"
                                                           : "-Inf error";
      drive.bad_step = step;
      drive.bad_error = bad;
      auto responder = made(r, 3);
      if (!responder) return "the factory made nothing";
      const Response response = respond(*responder, drive);
      const bo::ResponseStep& s = response.steps[step - 1];
      if (s.status != base::Status::not_finite)
        return describe(drive, step, s) + ": expected status not_finite";
      if (s.action.a1 != hal::kSafeAction.a1 || s.action.a2 != hal::kSafeAction.a2)
        return describe(drive, step, s) + ": expected the safe action (0, 0.5)";
      for (std::size_t i = 0; i < kContractSteps; ++i)
        if (!in_unit_square(response.steps[i].action))
          return describe(drive, i + 1, response.steps[i]) + ": outside [0, 1]^2 after a bad error";
    }
  return "";
}

std::string same_seed_same_actions(const ResponderUnderTest& r) {
  for (const Drive& drive : {kRising, kHostile}) {
    auto first = made(r, 11);
    auto second = made(r, 11);
    if (!first || !second) return "the factory made nothing";
    const Response a = respond(*first, drive);
    const Response b = respond(*second, drive);
    if (!same(a, b)) return std::string(drive.name) + ": two responders of seed 11 differ at " + first_difference(a, b);
  }
  return "";
}

std::string begin_starts_afresh(const ResponderUnderTest& r) {
  Drive earlier = kFalling;
  earlier.hostile_policy = true;
  earlier.bad_step = 5;
  auto used = made(r, 5);
  auto fresh = made(r, 5);
  if (!used || !fresh) return "the factory made nothing";
  (void)respond(*used, earlier);
  (void)respond(*used, kFalling);
  const Response after = respond(*used, kRising);
  const Response reference = respond(*fresh, kRising);
  if (!same(after, reference))
    return "a response after two others differs from a fresh responder's at " + first_difference(after, reference);
  return "";
}

std::string steered_as_registered(const ResponderUnderTest& r) {
  auto a = made(r, 9);
  auto b = made(r, 9);
  if (!a || !b) return "the factory made nothing";
  const Response rising = respond(*a, kRising);
  const Response falling = respond(*b, kFalling);  // the same policy actions, other errors
  const bool steered = !same(rising, falling);
  if (steered && !r.reads_error) return "registered as not reading e_t, but other errors give other actions at " +
                                        first_difference(rising, falling);
  if (!steered && r.reads_error) return "registered as reading e_t, but other errors give the same actions";
  return "";
}

using erm::test::opaque;

std::string response_allocates_nothing(const ResponderUnderTest& r) {
  auto responder = made(r, 2);  // start-up: may allocate
  if (!responder) return "the factory made nothing";
  {  // positive control: the counter sees an allocation made between the same calls
    erm::test::AllocationScope control;
    (void)respond(*responder, kRising);
    delete static_cast<int*>(opaque(new int(1)));
    if (control.allocations() == 0) return "the allocation counter saw nothing (positive control)";
  }
  auto fresh = made(r, 2);
  erm::test::AllocationScope scope;
  (void)respond(*fresh, kRising);   // the first response after construction
  (void)respond(*fresh, kHostile);  // and another
  const std::uint64_t allocations = scope.allocations();
  if (allocations != 0) return "two responses allocated " + std::to_string(allocations) + " times";
  return "";
}

constexpr std::array kClauses = {
    ResponderClause{"actions in [0, 1]^2, finite errors accepted", actions_in_range},
    ResponderClause{"a non-finite error: not_finite and the safe action", non_finite_error},
    ResponderClause{"the same seed gives the same actions", same_seed_same_actions},
    ResponderClause{"begin() starts afresh", begin_starts_afresh},
    ResponderClause{"steered by e_t exactly as registered", steered_as_registered},
    ResponderClause{"a response allocates nothing", response_allocates_nothing},
};

}  // namespace

std::span<const ResponderClause> responder_clauses() { return kClauses; }

}  // namespace erm::contract
