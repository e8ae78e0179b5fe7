#include <catch2/catch.hpp>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "algorithms/bo/gp_ucb_responder.hpp"
#include "algorithms/int8/int8_vae.hpp"
#include "algorithms/int8/quantizer.hpp"
#include "algorithms/vae/float_vae.hpp"
#include "algorithms/vae/parameters.hpp"
#include "drivers/clock/simulated_clock.hpp"
#include "hal/base/split_mix.hpp"
#include "runtime/executive/supervisor.hpp"
#include "tests/support/alloc_counter.hpp"

using namespace erm;
using namespace erm::executive;
using namespace std::chrono_literals;
using base::Status;

namespace {

const double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kNominal = 20.0;  // well below ULe = 35: the detector never fires on it
constexpr double kHigh = 100.0;    // a flat window of these fires as soon as it is full

// e_t as the test says; optionally charges compute time to a simulated clock, or allocates
// (the positive control of the allocation tests: an allocation inside the tick is seen).
class FakeObservation final : public ObservationModel {
 public:
  base::Result<double> reconstruction_error(const hal::Image&) noexcept override {
    ++calls;
    if (clock != nullptr) clock->advance(charge);
    if (allocate) sink = std::vector<int>(8, 1);
    return next;
  }
  // The corridor's e_t: `next_region`, and the size of the mask it was asked for.
  base::Result<double> region_error(const hal::Image&, const detection::PixelMask& region) noexcept override {
    last_region_pixels = region.count();
    return next_region;
  }
  base::Result<double> next = kNominal;
  base::Result<double> next_region = 1.0;
  std::size_t last_region_pixels = 0;
  int calls = 0;
  drivers::SimulatedClock* clock = nullptr;
  hal::Duration charge{};
  bool allocate = false;
  std::vector<int> sink;
};

// Records what the supervisor asked of it; fails with `fail_status` at step `fail_at`.
class ScriptedResponder final : public bo::Responder {
 public:
  static constexpr hal::Action kAction{0.1, 0.9};
  const char* name() const noexcept override { return "scripted"; }
  void begin(std::span<const double> errors_before) noexcept override {
    ++begins;
    before.assign(errors_before.begin(), errors_before.end());
    steps = 0;
  }
  bo::ResponseStep step(double error, hal::Action policy_action) noexcept override {
    ++steps;
    last_error = error;
    last_policy = policy_action;
    if (steps == fail_at) return {hal::kNeutralAction, fail_status};
    return {kAction, step_status};
  }
  int begins = 0;
  int steps = 0;
  std::vector<double> before;
  double last_error = kNan;
  hal::Action last_policy{};
  int fail_at = -1;
  Status fail_status = Status::io_error;
  Status step_status = Status::ok;
};

SupervisorConfig test_config() {
  SupervisorConfig c;  // detector: M = 15, K = 7, q = 3, ULe = 35; N = 30; timeouts 100 ms
  c.recovery_ticks = 3;
  return c;
}

bool same(hal::Action a, hal::Action b) { return a.a1 == b.a1 && a.a2 == b.a2; }

// One supervisor with fakes, fed one fresh frame and policy command per 50 ms tick.
struct Bench {
  explicit Bench(const SupervisorConfig& config = test_config()) { REQUIRE(supervisor.configure(config) == Status::ok); }

  FakeObservation model;
  ScriptedResponder responder;
  Supervisor supervisor{model, responder};
  hal::Image frame;
  hal::TimePoint now{std::chrono::seconds(100)};
  hal::Action policy{0.7, 0.4};
  bool trigger = false;
  bool no_frame = false;
  bool repeat_frame = false;
  hal::Duration frame_age{};
  hal::Duration policy_age{};
  double speed_mps = 5.56;  // cruising at 20 km/h
  double yaw_rate_radps = 0.0;
  hal::Duration vehicle_age{};

  TickInputs inputs() {
    if (!repeat_frame) {
      ++frame.sequence;
      frame.timestamp = now - frame_age;
    }
    TickInputs in;
    in.now = now;
    in.frame = no_frame ? nullptr : &frame;
    in.policy_action = policy;
    in.policy_timestamp = now - policy_age;
    in.manual_trigger = trigger;
    in.vehicle.speed_mps = speed_mps;
    in.vehicle.yaw_rate_radps = yaw_rate_radps;
    in.vehicle_timestamp = now - vehicle_age;
    return in;
  }
  TickOutput tick() {
    const TickOutput out = supervisor.tick(inputs());
    now += 50ms;
    return out;
  }
  TickOutput tick(double error) {
    model.next = error;
    return tick();
  }
  // From start-up: recovery_ticks healthy nominal ticks end the failsafe.
  void recover() {
    for (std::size_t k = 0; k < supervisor.config().recovery_ticks; ++k) (void)tick(kNominal);
    REQUIRE(supervisor.state() == SupervisorState::monitoring);
  }
  // Ticks with `error` until the detector starts a response; returns that tick's output.
  TickOutput tick_until_responding(double error, int max_ticks = 100) {
    for (int k = 0; k < max_ticks; ++k) {
      const TickOutput out = tick(error);
      if (out.state == SupervisorState::responding) return out;
    }
    FAIL("no response started");
    return {};
  }
  const Transition& last_transition() const { return supervisor.transitions().back(); }
};

void require_transition(const Transition& t, std::uint64_t tick, SupervisorState from, SupervisorState to,
                        TransitionReason reason) {
  CAPTURE(t.tick, to_string(t.from), to_string(t.to), to_string(t.reason));
  REQUIRE(t.tick == tick);
  REQUIRE(t.from == from);
  REQUIRE(t.to == to);
  REQUIRE(t.reason == reason);
}

}  // namespace

TEST_CASE("supervisor starts in failsafe and leaves it on the recovery_ticks-th healthy tick", "[supervisor]") {
  auto b = std::make_unique<Bench>();
  REQUIRE(b->supervisor.state() == SupervisorState::failsafe);
  for (int k = 0; k < 2; ++k) {
    const TickOutput out = b->tick(kNominal);
    REQUIRE(out.state == SupervisorState::failsafe);
    REQUIRE(same(out.action, hal::kSafeAction));
    REQUIRE(out.error == kNominal);  // the observation model runs in failsafe too
  }
  REQUIRE(b->supervisor.transitions().empty());
  const TickOutput third = b->tick(kNominal);
  REQUIRE(third.state == SupervisorState::monitoring);
  REQUIRE(same(third.action, b->policy));  // the recovering tick is already a monitoring tick
  REQUIRE(b->supervisor.transitions().size() == 1);
  require_transition(b->last_transition(), 2, SupervisorState::failsafe, SupervisorState::monitoring,
                     TransitionReason::inputs_recovered);
}

TEST_CASE("monitoring passes the policy's action through, sanitised, and runs the detector every tick", "[supervisor]") {
  auto b = std::make_unique<Bench>();
  b->recover();
  b->policy = {1.5, -0.2};  // out of range but finite: clamped, not a fault
  const TickOutput out = b->tick(kNominal);
  REQUIRE(out.state == SupervisorState::monitoring);
  REQUIRE(same(out.action, hal::Action{1.0, 0.0}));
  b->policy = {0.7, 0.4};
  // 3 errors went in during recovery, 1 just now: the window fills on the 15th.
  REQUIRE(b->supervisor.detector().window().size() == 4);
  for (int k = 0; k < 10; ++k) REQUIRE_FALSE(has(b->tick(kNominal).flags, TickFlag::detector_ready));
  const TickOutput full = b->tick(kNominal);
  REQUIRE(has(full.flags, TickFlag::detector_ready));
  REQUIRE_FALSE(has(full.flags, TickFlag::detector_fired));
  REQUIRE(full.margin == Approx(kNominal - 35.0));
  REQUIRE(b->model.calls == 3 + 1 + 10 + 1);
}

TEST_CASE("detector firing starts a response at once; it lasts N ticks, then monitoring resumes", "[supervisor]") {
  auto b = std::make_unique<Bench>();
  b->recover();
  const TickOutput fire = b->tick_until_responding(kHigh);
  const std::uint64_t t = fire.tick;
  REQUIRE(has(fire.flags, TickFlag::detector_fired));
  REQUIRE(fire.margin > 0.0);
  REQUIRE(fire.response_step == 1);  // step 1 is applied on the trigger tick
  REQUIRE(same(fire.action, ScriptedResponder::kAction));
  require_transition(b->last_transition(), t, SupervisorState::monitoring, SupervisorState::responding,
                     TransitionReason::detector_fired);
  // begin() got the window without the trigger tick's error: M - 1 = 14 values, oldest first.
  // The window stays frozen while responding, so it can be compared afterwards.
  REQUIRE(b->responder.begins == 1);
  const auto& window = b->supervisor.detector().window();
  REQUIRE(window.size() == 15);
  REQUIRE(b->responder.before.size() == 14);
  for (std::size_t k = 0; k < 14; ++k) REQUIRE(b->responder.before[k] == window[k]);
  REQUIRE(window.back() == kHigh);
  REQUIRE(b->responder.last_error == kHigh);
  REQUIRE(same(b->responder.last_policy, b->policy));

  for (std::uint16_t i = 2; i <= 30; ++i) {
    const TickOutput out = b->tick(kHigh);
    REQUIRE(out.state == SupervisorState::responding);
    REQUIRE(out.response_step == i);
    REQUIRE(same(out.action, ScriptedResponder::kAction));
  }
  REQUIRE(b->responder.steps == 30);
  const TickOutput after = b->tick(kNominal);
  REQUIRE(after.state == SupervisorState::monitoring);
  REQUIRE(after.response_step == 0);
  REQUIRE(same(after.action, b->policy));
  require_transition(b->last_transition(), t + 30, SupervisorState::responding, SupervisorState::monitoring,
                     TransitionReason::response_complete);
}

TEST_CASE("re-arm: after a response the detector needs M fresh errors before it can fire again", "[supervisor]") {
  SupervisorConfig config = test_config();
  config.response_steps = 5;
  auto b = std::make_unique<Bench>(config);
  b->recover();
  const std::uint64_t t = b->tick_until_responding(kHigh).tick;
  for (int i = 2; i <= 5; ++i) REQUIRE(b->tick(kHigh).state == SupervisorState::responding);
  // The error stays high: the same rise must not re-fire while the window refills.
  // Tick t + 5 is monitoring with 1 error in the window; the 15th, at t + 5 + 14, fires.
  for (int k = 0; k < 14; ++k) {
    const TickOutput out = b->tick(kHigh);
    CAPTURE(k);
    REQUIRE(out.state == SupervisorState::monitoring);
    REQUIRE_FALSE(has(out.flags, TickFlag::detector_ready));
    REQUIRE(b->supervisor.detector().window().size() == static_cast<std::size_t>(k + 1));
  }
  const TickOutput again = b->tick(kHigh);
  REQUIRE(again.tick == t + 5 + 14);
  REQUIRE(again.state == SupervisorState::responding);
  REQUIRE(b->responder.begins == 2);
  REQUIRE(b->responder.before.size() == 14);  // only errors from after the first response
}

TEST_CASE("the manual trigger's rising edge starts a response at once, once", "[supervisor]") {
  SupervisorConfig config = test_config();
  config.response_steps = 4;
  auto b = std::make_unique<Bench>(config);
  b->recover();
  (void)b->tick(11.0);
  (void)b->tick(12.0);
  b->trigger = true;  // held from here on, like a button kept pressed
  const TickOutput start = b->tick(13.0);
  REQUIRE_FALSE(has(start.flags, TickFlag::detector_ready));  // the detector could not have fired
  REQUIRE(has(start.flags, TickFlag::manual_trigger));
  REQUIRE(start.state == SupervisorState::responding);
  REQUIRE(start.response_step == 1);
  require_transition(b->last_transition(), start.tick, SupervisorState::monitoring, SupervisorState::responding,
                     TransitionReason::manual_trigger);
  // Oldest first, without the trigger tick's own error.
  REQUIRE(b->responder.before == std::vector<double>{kNominal, kNominal, kNominal, 11.0, 12.0});
  for (int i = 2; i <= 4; ++i) REQUIRE_FALSE(has(b->tick(kNominal).flags, TickFlag::manual_trigger));
  // Held: no second response after the first ends.
  for (int k = 0; k < 5; ++k) REQUIRE(b->tick(kNominal).state == SupervisorState::monitoring);
  REQUIRE(b->responder.begins == 1);
  // Released and pressed again: a new response.
  b->trigger = false;
  (void)b->tick(kNominal);
  b->trigger = true;
  REQUIRE(b->tick(kNominal).state == SupervisorState::responding);
  REQUIRE(b->responder.begins == 2);
}

TEST_CASE("a manual trigger while responding or in failsafe is ignored, not deferred", "[supervisor]") {
  SupervisorConfig config = test_config();
  config.response_steps = 3;
  auto b = std::make_unique<Bench>(config);
  // In failsafe (start-up): the edge is seen but does nothing.
  b->trigger = true;
  const TickOutput in_failsafe = b->tick(kNominal);
  REQUIRE(has(in_failsafe.flags, TickFlag::manual_trigger));
  REQUIRE(in_failsafe.state == SupervisorState::failsafe);
  b->trigger = false;
  (void)b->tick(kNominal);
  REQUIRE(b->tick(kNominal).state == SupervisorState::monitoring);
  REQUIRE(b->responder.begins == 0);
  // While responding: a second edge does not restart the response.
  b->trigger = true;
  REQUIRE(b->tick(kNominal).response_step == 1);
  b->trigger = false;
  (void)b->tick(kNominal);
  b->trigger = true;
  REQUIRE(b->tick(kNominal).response_step == 3);
  REQUIRE(b->tick(kNominal).state == SupervisorState::monitoring);
  REQUIRE(b->responder.begins == 1);
}

TEST_CASE("a stale camera frame is detected exactly past frame_timeout_ms", "[supervisor]") {
  auto b = std::make_unique<Bench>();
  b->recover();
  b->frame_age = 100ms;  // the boundary itself is still fresh
  REQUIRE(b->tick(kNominal).state == SupervisorState::monitoring);
  b->frame_age = 100ms + 1ns;
  const int calls = b->model.calls;
  const TickOutput out = b->tick(kNominal);
  REQUIRE(out.state == SupervisorState::failsafe);
  REQUIRE(same(out.action, hal::kSafeAction));
  REQUIRE(has(out.flags, TickFlag::frame_stale));
  REQUIRE(std::isnan(out.error));
  REQUIRE(b->model.calls == calls);  // a stale frame is not inferred
  require_transition(b->last_transition(), out.tick, SupervisorState::monitoring, SupervisorState::failsafe,
                     TransitionReason::frame_stale);
  REQUIRE(b->supervisor.detector().window().empty());  // a tick without e_t clears the window
}

TEST_CASE("no frame at all, or one dated after now, is stale", "[supervisor]") {
  auto b = std::make_unique<Bench>();
  b->recover();
  b->no_frame = true;
  REQUIRE(b->tick(kNominal).state == SupervisorState::failsafe);
  REQUIRE(b->last_transition().reason == TransitionReason::frame_stale);

  auto c = std::make_unique<Bench>();
  c->recover();
  c->frame_age = -1ns;
  REQUIRE(c->tick(kNominal).state == SupervisorState::failsafe);
  REQUIRE(c->last_transition().reason == TransitionReason::frame_stale);
}

TEST_CASE("a stale policy command is detected exactly past policy_timeout_ms", "[supervisor]") {
  SupervisorConfig config = test_config();
  config.policy_timeout_ms = 70;
  auto b = std::make_unique<Bench>(config);
  b->recover();
  b->policy_age = 70ms;
  REQUIRE(b->tick(kNominal).state == SupervisorState::monitoring);
  b->policy_age = 70ms + 1ns;
  const TickOutput out = b->tick(kNominal);
  REQUIRE(out.state == SupervisorState::failsafe);
  REQUIRE(has(out.flags, TickFlag::policy_stale));
  REQUIRE(out.error == kNominal);                          // the frame was fine: e_t is still measured...
  REQUIRE(b->supervisor.detector().window().size() == 5);  // ...and the window keeps filling
  require_transition(b->last_transition(), out.tick, SupervisorState::monitoring, SupervisorState::failsafe,
                     TransitionReason::policy_stale);
  b->policy_age = -1ns;  // from the future: not trusted either
  REQUIRE(has(b->tick(kNominal).flags, TickFlag::policy_stale));
}

TEST_CASE("NaN or Inf in the policy's action is a failsafe", "[supervisor]") {
  for (const hal::Action bad : {hal::Action{kNan, 0.5}, hal::Action{0.5, std::numeric_limits<double>::infinity()}}) {
    auto b = std::make_unique<Bench>();
    b->recover();
    b->policy = bad;
    const TickOutput out = b->tick(kNominal);
    REQUIRE(out.state == SupervisorState::failsafe);
    REQUIRE(same(out.action, hal::kSafeAction));
    REQUIRE(has(out.flags, TickFlag::policy_not_finite));
    REQUIRE(b->last_transition().reason == TransitionReason::policy_not_finite);
  }
}

TEST_CASE("an observation model without a usable e_t is a failsafe, with the reason", "[supervisor]") {
  struct Case {
    base::Result<double> result;
    TransitionReason reason;
  };
  const std::array<Case, 6> cases{{
      {Status::not_finite, TransitionReason::observation_not_finite},
      {kNan, TransitionReason::observation_not_finite},  // "ok" but NaN: the adapter is not trusted
      {std::numeric_limits<double>::infinity(), TransitionReason::observation_not_finite},
      {Status::io_error, TransitionReason::observation_invalid},
      {-0.5, TransitionReason::observation_invalid},
      {12288.0 + 1.0, TransitionReason::observation_invalid},
  }};
  for (std::size_t k = 0; k < cases.size(); ++k) {
    CAPTURE(k);
    auto b = std::make_unique<Bench>();
    b->recover();
    b->model.next = cases[k].result;
    const TickOutput out = b->tick();
    REQUIRE(out.state == SupervisorState::failsafe);
    REQUIRE(has(out.flags, TickFlag::observation_fault));
    REQUIRE(std::isnan(out.error));
    REQUIRE(b->last_transition().reason == cases[k].reason);
    REQUIRE(b->supervisor.detector().window().empty());
  }
  auto b = std::make_unique<Bench>();
  b->recover();
  REQUIRE(b->tick(12288.0).state == SupervisorState::monitoring);  // the domain's edge is valid
}

TEST_CASE("several faults at once: all flagged, the first in check order is the reason", "[supervisor]") {
  auto b = std::make_unique<Bench>();
  b->recover();
  b->frame_age = 1s;
  b->policy_age = 1s;
  b->policy = {kNan, kNan};
  const TickOutput out = b->tick(kNominal);
  REQUIRE(has(out.flags, TickFlag::frame_stale));
  REQUIRE(has(out.flags, TickFlag::policy_stale));
  REQUIRE(has(out.flags, TickFlag::policy_not_finite));
  REQUIRE(b->last_transition().reason == TransitionReason::frame_stale);
  REQUIRE(b->supervisor.transitions().size() == 2);  // recovered, then this one
}

TEST_CASE("failsafe recovery needs recovery_ticks healthy ticks in a row", "[supervisor]") {
  auto b = std::make_unique<Bench>();
  b->recover();
  b->frame_age = 1s;
  REQUIRE(b->tick(kNominal).state == SupervisorState::failsafe);
  b->frame_age = {};
  REQUIRE(b->tick(kNominal).state == SupervisorState::failsafe);  // 1 healthy
  REQUIRE(b->tick(kNominal).state == SupervisorState::failsafe);  // 2 healthy
  b->policy = {kNan, 0.5};                                        // the count restarts
  REQUIRE(b->tick(kNominal).state == SupervisorState::failsafe);
  REQUIRE(b->supervisor.transitions().size() == 2);  // staying in failsafe logs nothing new
  b->policy = {0.7, 0.4};
  REQUIRE(b->tick(kNominal).state == SupervisorState::failsafe);
  REQUIRE(b->tick(kNominal).state == SupervisorState::failsafe);
  const TickOutput back = b->tick(kNominal);
  REQUIRE(back.state == SupervisorState::monitoring);
  require_transition(b->last_transition(), back.tick, SupervisorState::failsafe, SupervisorState::monitoring,
                     TransitionReason::inputs_recovered);
}

TEST_CASE("a fault during a response abandons it; recovery returns to monitoring, not to the response", "[supervisor]") {
  auto b = std::make_unique<Bench>();
  b->recover();
  (void)b->tick_until_responding(kHigh);
  for (int i = 2; i <= 5; ++i) REQUIRE(b->tick(kHigh).response_step == i);
  b->policy_age = 1s;
  const TickOutput out = b->tick(kHigh);
  REQUIRE(out.state == SupervisorState::failsafe);
  REQUIRE(out.response_step == 0);
  REQUIRE(same(out.action, hal::kSafeAction));
  REQUIRE(b->responder.steps == 5);
  // Leaving a response clears the window; this tick's (usable) e_t starts a new one.
  REQUIRE(b->supervisor.detector().window().size() == 1);
  b->policy_age = {};
  for (int k = 0; k < 2; ++k) REQUIRE(b->tick(kNominal).state == SupervisorState::failsafe);
  const TickOutput back = b->tick(kNominal);
  REQUIRE(back.state == SupervisorState::monitoring);
  REQUIRE(back.response_step == 0);
  REQUIRE(b->responder.begins == 1);
}

TEST_CASE("a response step with an unusable status is a failsafe; jittered is usable", "[supervisor]") {
  auto b = std::make_unique<Bench>();
  b->responder.fail_at = 3;
  b->responder.step_status = Status::jittered;
  b->recover();
  const std::uint64_t t = b->tick_until_responding(kHigh).tick;
  const TickOutput second = b->tick(kHigh);
  REQUIRE(second.state == SupervisorState::responding);
  REQUIRE(second.responder_status == Status::jittered);
  const TickOutput failed = b->tick(kHigh);
  REQUIRE(failed.state == SupervisorState::failsafe);
  REQUIRE(failed.response_step == 3);  // which step failed, for the telemetry
  REQUIRE(failed.responder_status == Status::io_error);
  REQUIRE(has(failed.flags, TickFlag::responder_fault));
  REQUIRE(same(failed.action, hal::kSafeAction));  // not the responder's fallback
  require_transition(b->last_transition(), t + 2, SupervisorState::responding, SupervisorState::failsafe,
                     TransitionReason::responder_fault);
  REQUIRE(b->supervisor.detector().window().empty());
  // The inputs were healthy all along: the recovery count starts after the fault.
  for (int k = 0; k < 2; ++k) REQUIRE(b->tick(kNominal).state == SupervisorState::failsafe);
  REQUIRE(b->tick(kNominal).state == SupervisorState::monitoring);
}

TEST_CASE("a responder failing on the trigger tick logs both transitions on that tick", "[supervisor]") {
  auto b = std::make_unique<Bench>();
  b->responder.fail_at = 1;
  b->responder.fail_status = Status::capacity_exceeded;
  b->recover();
  b->trigger = true;
  const TickOutput out = b->tick(kNominal);
  REQUIRE(out.state == SupervisorState::failsafe);
  const auto& log = b->supervisor.transitions();
  REQUIRE(log.size() == 3);
  require_transition(log[1], out.tick, SupervisorState::monitoring, SupervisorState::responding,
                     TransitionReason::manual_trigger);
  require_transition(log[2], out.tick, SupervisorState::responding, SupervisorState::failsafe,
                     TransitionReason::responder_fault);
}

TEST_CASE("a repeated frame is flagged and still processed", "[supervisor]") {
  auto b = std::make_unique<Bench>();
  b->recover();
  b->repeat_frame = true;  // same sequence, same (still fresh) timestamp
  const TickOutput out = b->tick(kNominal);
  REQUIRE(has(out.flags, TickFlag::frame_repeated));
  REQUIRE(out.state == SupervisorState::monitoring);
  b->repeat_frame = false;
  REQUIRE_FALSE(has(b->tick(kNominal).flags, TickFlag::frame_repeated));
}

TEST_CASE("the telemetry ring holds every tick's output; the oldest are overwritten and counted", "[supervisor]") {
  SupervisorConfig config = test_config();
  config.response_steps = 4;
  auto b = std::make_unique<Bench>(config);
  std::vector<TickOutput> outputs;
  for (int k = 0; k < 3; ++k) outputs.push_back(b->tick(kNominal));
  b->trigger = true;
  for (int k = 0; k < 6; ++k) outputs.push_back(b->tick(30.0 + k));
  const auto& ring = b->supervisor.telemetry();
  REQUIRE(ring.size() == outputs.size());
  for (std::size_t k = 0; k < outputs.size(); ++k) {
    CAPTURE(k);
    REQUIRE(ring[k].tick == k);
    REQUIRE(ring[k].now == outputs[k].now);
    REQUIRE(ring[k].state == outputs[k].state);
    REQUIRE(ring[k].error == outputs[k].error);
    REQUIRE(ring[k].response_step == outputs[k].response_step);
    REQUIRE(same(ring[k].action, outputs[k].action));
    REQUIRE(ring[k].flags == outputs[k].flags);
  }
  REQUIRE(ring[3].response_step == 1);
  REQUIRE(ring[6].response_step == 4);
  REQUIRE(ring[7].state == SupervisorState::monitoring);
  REQUIRE(ring[3].compute_us == 0);  // no compute clock given

  for (std::size_t k = 0; k < Supervisor::kTelemetryCapacity; ++k) (void)b->tick(kNominal);
  REQUIRE(ring.size() == Supervisor::kTelemetryCapacity);
  REQUIRE(b->supervisor.telemetry_overwritten() == outputs.size());
  REQUIRE(ring.front().tick == outputs.size());
  REQUIRE(ring.back().tick == outputs.size() + Supervisor::kTelemetryCapacity - 1);

  TickOutput drained;
  REQUIRE(b->supervisor.telemetry().try_pop(drained));
  REQUIRE(drained.tick == outputs.size());
  b->supervisor.reset();
  REQUIRE(b->supervisor.telemetry().empty());
  REQUIRE(b->supervisor.transitions().empty());
  REQUIRE(b->supervisor.ticks() == 0);
  REQUIRE(b->supervisor.state() == SupervisorState::failsafe);
}

TEST_CASE("the transition log keeps the newest entries when full", "[supervisor]") {
  SupervisorConfig config = test_config();
  config.recovery_ticks = 1;
  auto b = std::make_unique<Bench>(config);
  // Two transitions per round: monitoring -> failsafe (stale policy), failsafe -> monitoring.
  (void)b->tick(kNominal);
  for (std::size_t k = 0; k < Supervisor::kTransitionCapacity; ++k) {
    b->policy_age = 1s;
    (void)b->tick(kNominal);
    b->policy_age = {};
    (void)b->tick(kNominal);
  }
  const auto& log = b->supervisor.transitions();
  REQUIRE(log.size() == Supervisor::kTransitionCapacity);
  REQUIRE(b->supervisor.transitions_overwritten() == Supervisor::kTransitionCapacity + 1);
  REQUIRE(log.back().reason == TransitionReason::inputs_recovered);
  REQUIRE(log.back().tick == 2 * Supervisor::kTransitionCapacity);
}

TEST_CASE("compute time is measured on the compute clock", "[supervisor]") {
  drivers::SimulatedClock clock;
  FakeObservation model;
  model.clock = &clock;
  model.charge = 1234us + 999ns;  // truncated to whole microseconds
  ScriptedResponder responder;
  auto supervisor = std::make_unique<Supervisor>(model, responder, &clock);
  hal::Image frame;
  TickInputs in;
  in.frame = &frame;
  const TickOutput out = supervisor->tick(in);
  REQUIRE(out.compute_us == 1234);
  REQUIRE(supervisor->telemetry().back().compute_us == 1234);
}

TEST_CASE("configure refuses invalid fields by name and keeps the previous configuration", "[supervisor]") {
  auto b = std::make_unique<Bench>();
  const auto bad = [](auto change) {
    SupervisorConfig c = test_config();
    change(c);
    return c;
  };
  const std::array<SupervisorConfig, 7> invalid{
      bad([](SupervisorConfig& c) { c.response_steps = 0; }),
      bad([](SupervisorConfig& c) { c.response_steps = 31; }),
      bad([](SupervisorConfig& c) { c.frame_timeout_ms = 0; }),
      bad([](SupervisorConfig& c) { c.policy_timeout_ms = 10'001; }),
      bad([](SupervisorConfig& c) { c.recovery_ticks = 0; }),
      bad([](SupervisorConfig& c) { c.detector.window_size = 2; }),
      bad([](SupervisorConfig& c) { c.detector.ule = kNan; }),
  };
  const std::array<const char*, 7> field{"response_steps", "response_steps", "frame_timeout_ms", "policy_timeout_ms",
                                         "recovery_ticks", "detector", "detector"};
  for (std::size_t k = 0; k < invalid.size(); ++k) {
    CAPTURE(k);
    REQUIRE(std::string(validate(invalid[k])).find(field[k]) == 0);
    REQUIRE(b->supervisor.configure(invalid[k]) == Status::invalid_argument);
  }
  REQUIRE(b->supervisor.config().recovery_ticks == 3);
  REQUIRE(*validate(SupervisorConfig{}) == '\0');
}

TEST_CASE("10,000 ticks with the GP-UCB responder allocate nothing", "[supervisor][alloc]") {
  FakeObservation model;
  auto responder = std::make_unique<bo::GpUcbResponder>();
  auto supervisor = std::make_unique<Supervisor>(model, *responder);
  REQUIRE(supervisor->configure(test_config()) == Status::ok);
  hal::Image frame;
  base::SplitMix64 noise(7);
  hal::TimePoint now{std::chrono::seconds(1)};

  // Nominal noise, a rise every 200 ticks (the detector fires), a manual trigger every 1,000, a
  // stale frame and a NaN error now and then: every state and transition, many times over.
  std::array<int, 3> ticks_in{};
  std::size_t responses = 0;
  const auto run = [&](int ticks, int first) {
    for (int k = first; k < first + ticks; ++k) {
      const int phase = k % 200;
      const double e = phase > 150 ? 20.0 + 2.0 * (phase - 150) : 20.0 + 3.0 * noise.uniform();
      model.next = (k % 1700 == 1699) ? base::Result<double>(kNan) : base::Result<double>(e);
      ++frame.sequence;
      frame.timestamp = (k % 1500 == 1400) ? now - 1s : now;
      TickInputs in;
      in.now = now;
      in.frame = &frame;
      in.policy_action = {0.6, 0.5};
      in.policy_timestamp = now;
      in.vehicle.speed_mps = 5.56;
      in.vehicle_timestamp = now;
      in.manual_trigger = k % 1000 == 500;
      const TickOutput out = supervisor->tick(in);
      ++ticks_in[static_cast<std::size_t>(out.state)];
      if (out.response_step == 1) ++responses;
      now += 50ms;
    }
  };
  run(400, 0);  // warm-up: first response, first failsafe

  {  // positive control: an allocation inside the tick path is seen
    erm::test::AllocationScope control;
    model.allocate = true;
    run(1, 400);
    model.allocate = false;
    REQUIRE(control.allocations() >= 1);
  }
  const std::size_t responses_before = responses;
  erm::test::AllocationScope scope;
  run(10'000, 401);
  REQUIRE(scope.allocations() == 0);
  REQUIRE(responses - responses_before >= 50);
  REQUIRE(ticks_in[static_cast<std::size_t>(SupervisorState::responding)] >= 1500);
  REQUIRE(ticks_in[static_cast<std::size_t>(SupervisorState::failsafe)] >= 10);
  REQUIRE(supervisor->transitions().size() >= 100);
  REQUIRE(responder->trace().step >= 1);
}

TEST_CASE("the VAE adapters run the float and int8 models on the tick path", "[supervisor][vae]") {
  std::vector<float> params(vae::kParameterCount);
  vae::initialise_parameters(params, 3);
  hal::Image frame;
  base::SplitMix64 rng(5);
  for (auto& p : frame.pixels) p = static_cast<std::uint8_t>(rng.next() % 256);
  const std::vector<const unsigned char*> calibration{frame.pixels.data()};
  const auto quantized = int8::quantize(params, calibration);
  auto float_vae = std::make_unique<vae::FloatVae>(params);
  auto int8_vae = std::make_unique<int8::Int8Vae>(quantized.model);
  FloatVaeObservation float_model(*float_vae);
  Int8VaeObservation int8_model(*int8_vae);
  ScriptedResponder responder;

  for (ObservationModel* model : {static_cast<ObservationModel*>(&float_model), static_cast<ObservationModel*>(&int8_model)}) {
    auto supervisor = std::make_unique<Supervisor>(*model, responder);
    hal::TimePoint now{std::chrono::seconds(1)};
    const auto tick = [&] {
      frame.timestamp = now;
      ++frame.sequence;
      TickInputs in;
      in.now = now;
      in.frame = &frame;
      in.policy_timestamp = now;
      in.vehicle.speed_mps = 5.56;
      in.vehicle_timestamp = now;
      now += 50ms;
      return supervisor->tick(in);
    };
    for (int k = 0; k < 12; ++k) (void)tick();
    REQUIRE(supervisor->state() == SupervisorState::monitoring);
    erm::test::AllocationScope scope;
    const TickOutput out = tick();
    REQUIRE(scope.allocations() == 0);
    REQUIRE(std::isfinite(out.error));
    REQUIRE(out.error > 0.0);
  }

  // A float model that produces NaN sends the supervisor to failsafe with that reason.
  params.back() = std::numeric_limits<float>::quiet_NaN();  // the last bias: straight into the sigmoid
  auto broken_vae = std::make_unique<vae::FloatVae>(params);
  FloatVaeObservation broken(*broken_vae);
  auto supervisor = std::make_unique<Supervisor>(broken, responder);
  hal::TimePoint now{std::chrono::seconds(1)};
  for (int k = 0; k < 12; ++k) {
    frame.timestamp = now;
    TickInputs in;
    in.now = now;
    in.frame = &frame;
    in.policy_timestamp = now;
    in.vehicle.speed_mps = 5.56;
    in.vehicle_timestamp = now;
    const TickOutput out = supervisor->tick(in);
    REQUIRE(out.state == SupervisorState::failsafe);
    REQUIRE(has(out.flags, TickFlag::observation_fault));
    now += 50ms;
  }
}

// ---------------------------------------------------------------------------------------------
// The arming rule (detector_arming.hpp): fire only once the window held steady driving.

TEST_CASE("arming: M steady ticks arm it; a speed spread above the bound, a slow car or a take-over disarm it", "[supervisor][arming]") {
  DetectorArming arming;
  arming.configure(ArmingConfig{}, 15);  // 1 m/s at the least, spread <= 0.5 m/s
  for (int k = 0; k < 14; ++k) REQUIRE_FALSE(arming.observe(true, 5.56));
  REQUIRE(arming.observe(true, 5.56));  // the 15th steady tick
  // Spread exactly at the bound still counts as steady; a hair above it does not.
  for (int k = 0; k < 14; ++k) (void)arming.observe(true, 5.0);
  REQUIRE(arming.observe(true, 5.5));
  REQUIRE_FALSE(arming.observe(true, 4.99));  // window now 5.0 .. 5.5 and 4.99: spread 0.51
  // Pulling away at 2 m/s^2 (0.1 m/s per tick): 15 ticks span 1.4 m/s, never steady.
  arming.reset();
  for (int k = 0; k < 40; ++k) REQUIRE_FALSE(arming.observe(true, 1.0 + 0.1 * k));
  // A crawl below min_speed_mps is not driving; nor is a take-over; nor an unknown speed.
  arming.reset();
  for (int k = 0; k < 30; ++k) REQUIRE_FALSE(arming.observe(true, 0.9));
  for (int k = 0; k < 15; ++k) (void)arming.observe(true, 5.56);
  REQUIRE(arming.armed());
  REQUIRE_FALSE(arming.observe(false, 5.56));  // a response or the failsafe
  for (int k = 0; k < 14; ++k) REQUIRE_FALSE(arming.observe(true, 5.56));
  REQUIRE(arming.observe(true, 5.56));
  REQUIRE_FALSE(arming.observe(true, kNan));
  // The first campaign's rule: armed whatever the speed.
  arming.configure(ArmingConfig{.require_steady = false}, 15);
  REQUIRE(arming.observe(false, kNan));
  REQUIRE(validate(ArmingConfig{.max_speed_spread_mps = 0.0})[0] != '\0');
  REQUIRE(validate(ArmingConfig{.min_speed_mps = kNan})[0] != '\0');
  REQUIRE(validate(ArmingConfig{})[0] == '\0');
}

TEST_CASE("arming: a rising error while the car pulls away does not start a response; steady again, it does", "[supervisor][arming]") {
  auto b = std::make_unique<Bench>();
  b->speed_mps = 0.0;  // standing after a stop
  b->recover();
  // Pulling away at 2 m/s^2 with e_t far above ULe: the detector fires every tick once its window
  // is full, but the window never holds steady driving, so nothing starts.
  int fired_unarmed = 0;
  for (int k = 0; k < 28; ++k) {
    b->speed_mps = 0.1 * k;
    const TickOutput out = b->tick(kHigh);
    REQUIRE(out.state == SupervisorState::monitoring);
    REQUIRE_FALSE(has(out.flags, TickFlag::detector_armed));
    fired_unarmed += has(out.flags, TickFlag::detector_fired) ? 1 : 0;
  }
  CHECK(fired_unarmed >= 10);
  // Cruising at 4 m/s (more than 0.5 m/s above the ramp's end): M = 15 steady ticks later the
  // firing starts the response.
  b->speed_mps = 4.0;
  for (int k = 0; k < 14; ++k) {
    const TickOutput out = b->tick(kHigh);
    REQUIRE(out.state == SupervisorState::monitoring);
  }
  const TickOutput armed = b->tick(kHigh);
  REQUIRE(has(armed.flags, TickFlag::detector_armed));
  REQUIRE(armed.state == SupervisorState::responding);
  REQUIRE(b->last_transition().reason == TransitionReason::detector_fired);
}

TEST_CASE("arming: a stale or implausible vehicle status is a fault only while the rule needs the speed", "[supervisor][arming]") {
  auto b = std::make_unique<Bench>();
  b->recover();
  b->vehicle_age = 150ms;  // older than vehicle_timeout_ms = 100
  const TickOutput stale = b->tick(kNominal);
  REQUIRE(stale.state == SupervisorState::failsafe);
  REQUIRE(has(stale.flags, TickFlag::vehicle_stale));
  REQUIRE(b->last_transition().reason == TransitionReason::vehicle_stale);
  b->vehicle_age = {};
  b->recover();
  b->speed_mps = -1.0;
  REQUIRE(b->tick(kNominal).state == SupervisorState::failsafe);
  b->speed_mps = kNan;
  REQUIRE(has(b->tick(kNominal).flags, TickFlag::vehicle_stale));

  SupervisorConfig config = test_config();
  config.arming.require_steady = false;
  auto c = std::make_unique<Bench>(config);
  c->vehicle_age = 10s;  // never received: not needed without the rule
  c->recover();
  const TickOutput fire = c->tick_until_responding(kHigh);
  REQUIRE_FALSE(has(fire.flags, TickFlag::vehicle_stale));
  REQUIRE(has(fire.flags, TickFlag::detector_armed));
}

// ---- the detector beyond the paper (issue 28) ----

TEST_CASE("corridor signal: the detector watches the corridor's e_t, of the path's curvature; the responder the whole frame's", "[supervisor][corridor]") {
  SupervisorConfig c = test_config();
  c.signal = DetectorSignal::corridor;
  c.detector.ule = 2.0;  // on the corridor's e_t
  auto b = std::make_unique<Bench>(c);
  b->recover();
  // Straight: the straight corridor's mask; the detector's input is the corridor's e_t.
  b->model.next_region = 1.0;
  TickOutput out = b->tick(kHigh);  // the whole frame's e_t is high, the corridor's is not
  const std::size_t straight = b->model.last_region_pixels;
  REQUIRE(out.error == kHigh);
  REQUIRE(out.detector_input == 1.0);
  detection::CorridorMasks bank;
  bank.build(c.camera, c.corridor);
  REQUIRE(straight == bank.for_curvature(0.0).count());
  // Turning left at 0.2 rad/s and 5.56 m/s: curvature 0.036, its bin's mask.
  b->yaw_rate_radps = 0.2;
  (void)b->tick(kHigh);
  REQUIRE(b->model.last_region_pixels == bank.for_curvature(0.2 / 5.56).count());
  REQUIRE(b->model.last_region_pixels != straight);
  // The whole frame's e_t never fires it; the corridor's does, and the responder's history is
  // the whole frame's errors.
  b->yaw_rate_radps = 0.0;
  for (int k = 0; k < 40; ++k) REQUIRE(b->tick(kHigh).state == SupervisorState::monitoring);
  b->model.next_region = 5.0;
  (void)b->tick_until_responding(kHigh);
  REQUIRE(b->responder.begins == 1);
  REQUIRE_FALSE(b->responder.before.empty());
  for (double e : b->responder.before) REQUIRE(e == kHigh);
  REQUIRE(b->responder.last_error == kHigh);
}

TEST_CASE("corridor signal: a model without region errors is an observation fault", "[supervisor][corridor]") {
  SupervisorConfig c = test_config();
  c.signal = DetectorSignal::corridor;
  auto b = std::make_unique<Bench>(c);
  b->recover();
  b->model.next_region = Status::invalid_argument;
  const TickOutput out = b->tick(kNominal);
  REQUIRE(out.state == SupervisorState::failsafe);
  REQUIRE(has(out.flags, TickFlag::observation_fault));
}

TEST_CASE("arming with the detectors beyond the paper: no firing before the window is steady, none again on the same rise", "[supervisor][arming]") {
  SupervisorConfig c = test_config();
  c.detector.rule = detection::DetectionRule::persistence;
  c.detector.persistence_count = 3;
  c.detector.persistence_window = 3;
  c.detector.median_window = 5;
  auto b = std::make_unique<Bench>(c);
  // High from the very first tick: the start-up failsafe, then M steady ticks (and the median's
  // W - 1) before the first response: never earlier.
  std::size_t first = 0;
  for (std::size_t k = 0; k < 100; ++k) {
    if (b->tick(kHigh).state == SupervisorState::responding) {
      first = k;
      break;
    }
  }
  REQUIRE(first >= c.recovery_ticks - 1 + c.detector.window_size - 1);
  // After the response (N ticks) the same high error refills the window: the next response
  // starts on the (M + W - 1)-th monitoring tick, the first with a full window, not at once.
  std::size_t ticks = 0;
  while (b->supervisor.state() == SupervisorState::responding) {
    (void)b->tick(kHigh);
    ++ticks;
  }
  REQUIRE(ticks == c.response_steps);  // N - 1 more response steps, then the first monitoring tick
  std::size_t monitoring = 1;
  while (b->tick(kHigh).state != SupervisorState::responding && monitoring < 100) ++monitoring;
  REQUIRE(monitoring + 1 == c.detector.window_size + c.detector.median_window - 1);
}
