// The autopilot and closed-loop episodes (issue 4): the no-action responder collides in every
// scenario, the autopilot drives an hour per direction cleanly, braking and swerving at the
// trigger behave as the physics says, runs repeat exactly, leaving the road hits something, and
// the step API with the camera (sim::Simulator) gives the renderer's frames and allocates
// nothing per step.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iostream>
#include <limits>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "hal/types/image.hpp"
#include "sim/episode/run.hpp"
#include "sim/render/lighting.hpp"
#include "sim/scenario/scenario.hpp"
#include "sim/simulator/simulator.hpp"
#include "sim/world/town_map.hpp"
#include "tests/support/alloc_counter.hpp"

using namespace erm;
using namespace erm::sim;

namespace {

// The episode headers only forward-declare the map (see sim/episode/episode_setup.hpp).
const TownMap& town() { return nominal_town(); }

const std::vector<Scenario>& suite() {
  static const std::vector<Scenario> scenarios = load_suite(ERM_SCENARIO_DIR);
  return scenarios;
}

// Before the trigger the autopilot drives; from the first tick within the scenario's manual
// trigger distance (along the lane, centre to centre) the response holds `response`.
Controller at_trigger(hal::Action response, double trigger_distance_m) {
  return [response, trigger_distance_m, triggered = false](const Episode& episode,
                                                           Autopilot& autopilot) mutable {
    triggered = triggered || episode.obstacle_distance().along_lane_m <= trigger_distance_m;
    if (triggered) return Command{response, Driver::responder};
    return Command{autopilot.act(episode.vehicle()), Driver::policy};
  };
}

std::string bytes_of(const std::vector<TickRecord>& series) {
  std::string out;
  auto put = [&out](const auto& value) {
    char raw[sizeof value];
    std::memcpy(raw, &value, sizeof value);
    out.append(raw, sizeof value);
  };
  for (const TickRecord& r : series) {
    put(r.tick), put(r.time_s), put(r.pose.x_m), put(r.pose.y_m), put(r.pose.yaw_rad);
    put(r.speed_mps), put(r.action.a1), put(r.action.a2), put(r.driver), put(r.lane_error_m);
    put(r.clearance_m);
  }
  return out;
}

}  // namespace

TEST_CASE("no-action responder: every scenario collides with its obstacle, for every seed") {
  for (const Scenario& scenario : suite()) {
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
      const ScenarioDraw d = draw(scenario, seed, 0);
      const RunResult run = run_scenario(town(), scenario, d);
      INFO("scenario " << scenario.id << " seed " << seed);
      REQUIRE(run.outcome.end == EndReason::collision);
      REQUIRE(run.outcome.collision->with == HitKind::obstacle);
      // Still at cruising speed on impact: the autopilot never brakes for it.
      REQUIRE(run.outcome.collision->speed_mps == Approx(d.speed_kmh / 3.6).margin(0.3));
      REQUIRE(!run.outcome.first_kerb_strike_tick);
      if (seed == 1) {
        std::cout << "scenario " << scenario.id << ": collision after " << run.outcome.collision->time_s
                  << " s at " << run.outcome.collision->speed_mps * 3.6 << " km/h\n";
      }
    }
  }
}

TEST_CASE("the autopilot drives one simulated hour in each direction without an event") {
  constexpr double kHour_s = 3600.0;
  constexpr double kTrackingBound_m = 0.3;
  for (const auto& [lane, speed_kmh] : {std::pair{Lane::forward, 30.0}, std::pair{Lane::backward, 20.0}}) {
    const RunResult run = run_nominal(town(), 7, kHour_s, lane, speed_kmh);
    REQUIRE(run.outcome.end == EndReason::elapsed);
    REQUIRE(run.outcome.ticks == 72000);
    REQUIRE(!run.outcome.collision);
    REQUIRE(!run.outcome.first_kerb_strike_tick);
    REQUIRE(!run.outcome.first_off_road_tick);
    double max_error_m = 0.0, min_speed = 1e9, max_speed = 0.0;
    for (const TickRecord& r : run.series) {
      max_error_m = std::max(max_error_m, std::abs(r.lane_error_m));
      if (r.tick > 100) min_speed = std::min(min_speed, r.speed_mps), max_speed = std::max(max_speed, r.speed_mps);
    }
    std::cout << (lane == Lane::forward ? "forward" : "backward") << " at " << speed_kmh
              << " km/h: max lane error " << max_error_m << " m, speed " << min_speed * 3.6 << ".."
              << max_speed * 3.6 << " km/h\n";
    REQUIRE(max_error_m < kTrackingBound_m);
    REQUIRE(min_speed * 3.6 == Approx(speed_kmh).margin(0.5));
    REQUIRE(max_speed * 3.6 == Approx(speed_kmh).margin(0.5));
  }
}

TEST_CASE("full brake at the manual trigger distance from 20 km/h stops as the physics says") {
  for (const Scenario& scenario : suite()) {
    const RunResult run = run_scenario(town(), scenario, draw(scenario, 3, 0),
                                       at_trigger(hal::kSafeAction, scenario.manual_trigger_distance_m));
    INFO("scenario " << scenario.id);
    REQUIRE(run.outcome.at_trigger);
    const std::uint32_t trigger = *run.outcome.trigger_tick;
    // The speed when the full brake begins (the tick before the first responder tick).
    const double v0 = run.series[trigger - 1].speed_mps;
    const VehicleParams p;
    // v^2 / (2a) plus the brake-lag term (test_vehicle.cpp); resistances shorten it a little.
    const double stopping_m = v0 * v0 / (2.0 * p.max_brake_decel_mps2) + v0 * p.brake_lag_s -
                              0.5 * p.max_brake_decel_mps2 * p.brake_lag_s * p.brake_lag_s;
    const double gap_at_trigger_m = run.outcome.at_trigger->bumper_gap_m;
    if (gap_at_trigger_m > stopping_m + 0.1) {
      REQUIRE(run.outcome.end == EndReason::stopped);
      // The path driven from the trigger to the stop is the stopping distance. (The footprints'
      // gap closes by a little less on the curves, where the path is an arc.)
      double braked_m = 0.0;
      for (std::size_t i = trigger; i < run.series.size(); ++i) {
        braked_m += norm(run.series[i].pose.position() - run.series[i - 1].pose.position());
      }
      REQUIRE(braked_m == Approx(stopping_m).margin(0.05));
      REQUIRE(run.outcome.min_clearance_m == Approx(gap_at_trigger_m - stopping_m).margin(0.15));
    } else if (gap_at_trigger_m < stopping_m - 0.1) {
      REQUIRE(run.outcome.end == EndReason::collision);
    }
    std::cout << "scenario " << scenario.id << ": gap at trigger " << gap_at_trigger_m
              << " m, stopping " << stopping_m << " m, final gap " << run.outcome.min_clearance_m << " m\n";
  }
}

namespace {
Outcome drive_with_rule(const Scenario& scenario, const EndRule& rule, const Controller& controller) {
  Episode episode(town(), make_setup(scenario, draw(scenario, 3, 0)));
  episode.set_end_rule(rule);
  Autopilot autopilot(episode.road(), episode.model().params(), episode.lane(), episode.target_speed_mps());
  while (!episode.done()) {
    const Command command = controller(episode, autopilot);
    episode.step(command.action, command.driver);
  }
  return episode.outcome();
}
}  // namespace

// METHOD.md D4 on worked episodes: a stop in front of the obstacle ends the run at once, a stop
// far short of it does not, and a run still short of the obstacle at the episode's end is held up.
TEST_CASE("end rule D4: stopped within 10 m ends at once, farther out the run goes on to held up") {
  const Scenario& scenario = suite().front();
  const Controller brake_from_start = [](const Episode&, Autopilot&) {
    return Command{hal::kSafeAction, Driver::responder};
  };
  // Full brake from 60 m out: the car stands far short of the obstacle for the rest of the 30 s.
  const Outcome far_short = drive_with_rule(scenario, EndRule::paper(), brake_from_start);
  REQUIRE(far_short.end == EndReason::held_up);
  CHECK(!far_short.success());
  CHECK(far_short.min_clearance_m > 10.0);
  CHECK(far_short.ticks == 600);  // the episode's 30 s
  // The first campaign's rule counted the same run a success after 1 s of standstill.
  const Outcome legacy = drive_with_rule(scenario, EndRule::first_campaign(), brake_from_start);
  REQUIRE(legacy.end == EndReason::stopped);
  CHECK(legacy.success());
  CHECK(legacy.ticks < far_short.ticks);

  // Full brake held from the manual trigger (12 m centre to centre) stops a few metres short:
  // success, on the first tick below 0.1 m/s (the first campaign's rule waited 1 s more).
  const Outcome near = drive_with_rule(scenario, EndRule::paper(), at_trigger(hal::kSafeAction, scenario.manual_trigger_distance_m));
  REQUIRE(near.end == EndReason::stopped);
  CHECK(near.success());
  CHECK(near.min_clearance_m < 10.0);
  const Outcome near_legacy =
      drive_with_rule(scenario, EndRule::first_campaign(), at_trigger(hal::kSafeAction, scenario.manual_trigger_distance_m));
  CHECK(near_legacy.end == EndReason::stopped);
  CHECK(near_legacy.ticks >= near.ticks + 19);  // 1 s of standing, less the last slow ticks
}

TEST_CASE("end rule D4: passing the obstacle ends the run as a success, not the episode's end") {
  // The obstacle moved into the oncoming lane (3.5 m to the left): the autopilot, holding its
  // lane, drives past it. The run ends on the first tick the footprint is clear beyond it:
  // the ego centre more than half the car plus the obstacle's radius past its centre.
  const Scenario& scenario = suite().front();  // a 4.5 m car: radius about 2.5 m
  ScenarioDraw d = draw(scenario, 3, 0);
  d.lateral_offset_m = 3.5;
  Episode episode(town(), make_setup(scenario, d));
  Autopilot autopilot(episode.road(), episode.model().params(), episode.lane(), episode.target_speed_mps());
  double along_before_end_m = 0.0;
  while (!episode.done()) {
    along_before_end_m = episode.obstacle_distance().along_lane_m;
    episode.step(autopilot.act(episode.vehicle()));
  }
  const Outcome& o = episode.outcome();
  REQUIRE(o.end == EndReason::passed);
  CHECK(o.success());
  CHECK(!o.collision);
  const double passed_at_m = -(0.5 * VehicleParams{}.length_m + 2.5);
  CHECK(episode.obstacle_distance().along_lane_m < passed_at_m + 0.1);
  CHECK(along_before_end_m > passed_at_m - 0.5);  // it ended on the first tick beyond
  // The first campaign's rule has no passing end: the same drive runs out its 30 s, a success.
  Episode legacy(town(), make_setup(scenario, d));
  legacy.set_end_rule(EndRule::first_campaign());
  Autopilot pilot(legacy.road(), legacy.model().params(), legacy.lane(), legacy.target_speed_mps());
  while (!legacy.done()) legacy.step(pilot.act(legacy.vehicle()));
  CHECK(legacy.outcome().end == EndReason::elapsed);
  CHECK(legacy.outcome().success());
}

TEST_CASE("end rule D4: an obstacle-free drive ends when its time has elapsed") {
  const RunResult run = run_nominal(town(), 3, 5.0, Lane::forward, 20.0);
  CHECK(run.outcome.end == EndReason::elapsed);
  CHECK(run.outcome.ticks == 100);
}

TEST_CASE("a swerve into the adjacent lane at the trigger avoids a small obstacle") {
  // a2 < 0.5 steers left, towards the oncoming lane; coasting.
  int avoided = 0;
  for (const Scenario& scenario : suite()) {
    Controller swerve = at_trigger({0.5, 0.0}, scenario.manual_trigger_distance_m);
    const RunResult run = run_scenario(town(), scenario, draw(scenario, 1, 0), swerve);
    if (!run.outcome.collision || run.outcome.collision->with != HitKind::obstacle) ++avoided;
  }
  std::cout << "swerve avoided the obstacle in " << avoided << " of 9 scenarios\n";
  REQUIRE(avoided >= 1);
}

namespace {

// Someone else changes lanes (ticks 10..39, pursuit of the other lane), then
// the autopilot has the car back. Returns the run; `params` are the autopilot's.
RunResult lane_change_then_autopilot(const Scenario& scenario, double speed_kmh, AutopilotParams params) {
  ScenarioDraw d = draw(scenario, 1, 0);
  d.speed_kmh = speed_kmh;
  auto pilot = std::make_shared<std::optional<Autopilot>>();
  return run_scenario(town(), scenario, d, [pilot, params, speed_kmh](const Episode& episode, Autopilot&) {
    if (!*pilot) pilot->emplace(town().road(), VehicleParams{}, Lane::forward, speed_kmh / 3.6, params);
    Autopilot& a = **pilot;
    hal::ActuatorCommand c = a.command(episode.vehicle());
    const bool changing = episode.tick() >= 10 && episode.tick() < 40;
    // A brisk but drivable lane change: at most a fifth of full lock at 20 km/h, an eighth at 30.
    const double limit = speed_kmh > 25.0 ? 0.12 : 0.2;
    if (changing) c.steering = std::clamp(a.steering_towards(episode.vehicle(), Lane::backward), -limit, limit);
    return Command{hal::from_actuator_command(c), changing ? Driver::responder : Driver::policy};
  });
}

}  // namespace

// After a lane change someone else steered (the swerve, or a response that went round the
// obstacle), the worst-case agent must still follow the road: back into its lane without
// crossing it by more than a few decimetres, never over a kerb. The positive control is the
// pursuit without its recovery lookahead, which at 30 km/h overshoots across the road.
TEST_CASE("the autopilot returns to its lane after a lane change without leaving the road") {
  for (const double speed_kmh : {20.0, 30.0}) {
    for (const Scenario& scenario : suite()) {
      INFO("scenario " << scenario.id << " at " << speed_kmh << " km/h");
      const RunResult run = lane_change_then_autopilot(scenario, speed_kmh, AutopilotParams{});
      REQUIRE(!run.outcome.first_kerb_strike_tick);
      REQUIRE((!run.outcome.collision || run.outcome.collision->with == HitKind::obstacle));
      // 0.7-2.2 m into the other lane at the hand-back; back within 0.2 m 6 s later, and the
      // overshoot past the centre (negative: right of it) under 0.3 m.
      double overshoot_m = 0.0, error_at_6s_m = 1e9;
      for (const TickRecord& r : run.series) {
        if (r.tick < 40) continue;
        overshoot_m = std::max(overshoot_m, -r.lane_error_m);
        if (r.tick == 40 + 120) error_at_6s_m = std::abs(r.lane_error_m);
      }
      CHECK(overshoot_m < 0.3);
      if (run.series.size() > 160) CHECK(error_at_6s_m < 0.2);
    }
  }
  AutopilotParams without_recovery;
  without_recovery.lookahead_per_offset = 0.0;
  int left_the_road = 0;
  for (const Scenario& scenario : suite()) {
    const RunResult run = lane_change_then_autopilot(scenario, 30.0, without_recovery);
    left_the_road += run.outcome.first_kerb_strike_tick ? 1 : 0;
  }
  CHECK(left_the_road >= 5);
}

TEST_CASE("a nominal drive may start displaced and turned; the autopilot brings it back") {
  constexpr double kDegree = std::numbers::pi / 180.0;
  // Displaced and turned towards the other lane, where there is room for the recovery (towards
  // the kerb, 0.85 m from the footprint, such a start may strike it: that is the physics).
  for (const auto& [lane, lateral_m, heading_deg] : {std::tuple{Lane::forward, 0.8, 20.0}, std::tuple{Lane::backward, 0.5, 25.0}}) {
    INFO((lane == Lane::forward ? "forward" : "backward") << ", turned " << heading_deg << " degrees");
    // Builder chains are wrapped by hand: with no column limit clang-format would join them.
    // clang-format off
    const NominalStart start{.loop_fraction = 0.2, .lane = lane, .speed_mps = 20.0 / 3.6, .duration_s = 10.0,
                             .lateral_offset_m = lateral_m, .heading_offset_rad = heading_deg * kDegree};
    // clang-format on
    Episode episode(town(), start);
    // The start pose, against the lane pose computed here from the loop's own geometry.
    const Pose2 on_lane = town().road().lane_pose(0.2 * town().road().length_m(), lane);
    const Pose2 pose = episode.vehicle().pose;
    const Vec2 left_of_lane = unit_at(on_lane.yaw_rad + std::numbers::pi / 2.0);
    CHECK(dot(pose.position() - on_lane.position(), left_of_lane) == Approx(lateral_m).margin(1e-9));
    CHECK(dot(pose.position() - on_lane.position(), on_lane.heading()) == Approx(0.0).margin(1e-9));
    CHECK(wrap_angle(pose.yaw_rad - on_lane.yaw_rad) == Approx(heading_deg * kDegree).margin(1e-9));

    Autopilot autopilot(town().road(), episode.model().params(), lane, start.speed_mps);
    while (!episode.done()) (void)episode.step(autopilot.act(episode.vehicle()));
    REQUIRE(episode.outcome().end == EndReason::elapsed);
    CHECK(!episode.outcome().first_kerb_strike_tick);
    // Back within the nominal tracking bound (0.3 m, the hour test's) in the last 5 s.
    double late_error_m = 0.0;
    for (const TickRecord& r : episode.series())
      if (r.tick > 100) late_error_m = std::max(late_error_m, std::abs(r.lane_error_m));
    CHECK(late_error_m < 0.3);
    CHECK(std::abs(episode.series().front().lane_error_m) > 0.4);  // the control: it did start off the lane
  }
}

TEST_CASE("same scenario, draw and controller: byte-identical time series") {
  const Scenario& scenario = suite()[5];
  const ScenarioDraw d = draw(scenario, 11, 2);
  // Fresh controllers: at_trigger's latch is state of the controller, not of the episode.
  const double trigger_m = scenario.manual_trigger_distance_m;
  const RunResult a = run_scenario(town(), scenario, d, at_trigger(hal::kSafeAction, trigger_m));
  const RunResult b = run_scenario(town(), scenario, d, at_trigger(hal::kSafeAction, trigger_m));
  REQUIRE(a.series.size() > 100);
  const bool same = bytes_of(a.series) == bytes_of(b.series);  // not REQUIRE'd raw: binary
  REQUIRE(same);
  const RunResult other = run_scenario(town(), scenario, draw(scenario, 12, 2),
                                       at_trigger(hal::kSafeAction, trigger_m));
  const bool other_differs = bytes_of(other.series) != bytes_of(a.series);
  REQUIRE(other_differs);
}

TEST_CASE("steering off the road ends in a collision with the street furniture") {
  // A steady left turn from the start (a2 = 0.4: a fifth of full lock, a ~24 m circle; full
  // lock's 4.3 m circle can stay on the road): across the oncoming lane, over the kerb and into
  // whatever stands beside the road.
  for (const Scenario& scenario : suite()) {
    const RunResult run = run_scenario(town(), scenario, draw(scenario, 1, 0),
                                       [](const Episode&, Autopilot&) {
                                         return Command{{0.6, 0.4}, Driver::responder};
                                       });
    INFO("scenario " << scenario.id);
    REQUIRE(run.outcome.first_kerb_strike_tick);
    REQUIRE(run.outcome.end == EndReason::collision);
    REQUIRE(run.outcome.collision->with != HitKind::obstacle);
    REQUIRE(*run.outcome.first_kerb_strike_tick < run.outcome.collision->tick);
    // Leaving the road (a corner beyond the sidewalk) is recorded on the way, after the kerb.
    REQUIRE(run.outcome.first_off_road_tick);
    REQUIRE(*run.outcome.first_off_road_tick >= *run.outcome.first_kerb_strike_tick);
    REQUIRE(*run.outcome.first_off_road_tick <= run.outcome.collision->tick);
  }
}

namespace {

Lighting lighting_of(const ScenarioDraw& d) {
  return make_lighting(d.sun_elevation_deg, d.sun_azimuth_deg, d.brightness, d.haze);
}

}  // namespace

TEST_CASE("the step API with the camera: each step renders the frame at the new state") {
  const Scenario& scenario = suite()[3];  // 4: C red car
  const ScenarioDraw d = draw(scenario, 2, 0);
  Simulator simulator(Episode(town(), make_setup(scenario, d)), CameraConfig{}, lighting_of(d),
                      d.noise_seed);
  Episode reference(town(), make_setup(scenario, d));
  Renderer renderer{CameraConfig{}};
  const std::vector<ObstaclePrimitive> obstacle = render_primitives(reference.obstacle_parts());
  REQUIRE(obstacle.size() == scenario.obstacle.parts.size());
  Autopilot a(town().road(), VehicleParams{}, Lane::forward, reference.target_speed_mps());
  Autopilot b(town().road(), VehicleParams{}, Lane::forward, reference.target_speed_mps());
  hal::Image frame, expected;
  for (int i = 0; i < 40; ++i) {
    const StepResult got = simulator.step(a.act(simulator.vehicle()), Driver::policy, frame);
    const StepResult want = reference.step(b.act(reference.vehicle()));
    renderer.render(town(), obstacle, reference.vehicle().pose, lighting_of(d), d.noise_seed,
                    reference.tick(), expected);
    REQUIRE(got.done == want.done);
    REQUIRE(simulator.vehicle().pose.x_m == reference.vehicle().pose.x_m);
    REQUIRE(frame.sequence == reference.tick());
    const bool same_frame = frame.pixels == expected.pixels;
    REQUIRE(same_frame);
  }
  // Determinism through the step API: a second simulator from the same draw gives the same
  // bytes, frame by frame; another draw does not.
  auto frames_of = [&](const ScenarioDraw& draw_used) {
    Simulator sim(Episode(town(), make_setup(scenario, draw_used)), CameraConfig{},
                  lighting_of(draw_used), draw_used.noise_seed);
    Autopilot autopilot(town().road(), VehicleParams{}, Lane::forward,
                        sim.episode().target_speed_mps());
    std::vector<std::uint8_t> bytes;
    hal::Image image;
    for (int i = 0; i < 10; ++i) {
      (void)sim.step(autopilot.act(sim.vehicle()), Driver::policy, image);
      bytes.insert(bytes.end(), image.pixels.begin(), image.pixels.end());
    }
    return bytes;
  };
  const bool repeats = frames_of(d) == frames_of(d);
  REQUIRE(repeats);
  const bool varies = frames_of(d) != frames_of(draw(scenario, 3, 0));
  REQUIRE(varies);
}

TEST_CASE("an episode step allocates nothing after start-up, with and without the camera") {
  {  // positive control: the counter sees a vector's buffer
    erm::test::AllocationScope control;
    std::vector<double> buffer(16, 1.0);
    REQUIRE(control.allocations() >= 1);
    REQUIRE(buffer[3] == 1.0);
  }
  const Scenario& scenario = suite()[5];  // 6: D blue car, on a curve
  const ScenarioDraw d = draw(scenario, 1, 0);

  SECTION("physics and autopilot, through the collision and beyond the end") {
    Episode episode(town(), make_setup(scenario, d));
    Autopilot autopilot(town().road(), episode.model().params(), episode.lane(),
                        episode.target_speed_mps());
    erm::test::AllocationScope scope;
    int steps = 0;
    for (; steps < 2000 && !episode.done(); ++steps) {
      // The responder's ticks mark the trigger (an obstacle-distance query) once.
      const Driver driver = steps < 100 ? Driver::policy : Driver::responder;
      (void)episode.step(autopilot.act(episode.vehicle()), driver);
    }
    (void)episode.step(autopilot.act(episode.vehicle()));  // after the end: a no-op
    REQUIRE(scope.allocations() == 0);
    REQUIRE(episode.outcome().end == EndReason::collision);  // it ran to the end
    REQUIRE(steps > 100);
  }
  SECTION("with the camera rendering into a preallocated image") {
    Simulator simulator(Episode(town(), make_setup(scenario, d)), CameraConfig{}, lighting_of(d),
                        d.noise_seed);
    Autopilot autopilot(town().road(), VehicleParams{}, Lane::forward,
                        simulator.episode().target_speed_mps());
    hal::Image frame;
    erm::test::AllocationScope scope;
    simulator.render(frame);
    int steps = 0;
    for (; steps < 2000 && !simulator.episode().done(); ++steps) {
      (void)simulator.step(autopilot.act(simulator.vehicle()), Driver::policy, frame);
    }
    REQUIRE(scope.allocations() == 0);
    REQUIRE(simulator.episode().outcome().end == EndReason::collision);
    REQUIRE(steps > 100);
  }
  SECTION("a nominal drive") {
    Episode episode(town(), NominalStart{.loop_fraction = 0.3, .lane = Lane::backward, .speed_mps = 30.0 / 3.6, .duration_s = 30.0});
    Autopilot autopilot(town().road(), episode.model().params(), Lane::backward, 30.0 / 3.6);
    erm::test::AllocationScope scope;
    while (!episode.done()) (void)episode.step(autopilot.act(episode.vehicle()));
    REQUIRE(scope.allocations() == 0);
    REQUIRE(episode.outcome().ticks == 600);
  }
}
