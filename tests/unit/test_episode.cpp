// The autopilot and closed-loop episodes (issue 4): the no-action responder collides in every
// scenario, the autopilot drives an hour per direction cleanly, braking and swerving at the
// trigger behave as the physics says, runs repeat exactly, and leaving the road hits something.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

#include "sim/episode/run.hpp"
#include "sim/scenario/scenario.hpp"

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
  }
}
