#include "sim/experiment/closed_loop.hpp"

#include <chrono>
#include <limits>
#include <stdexcept>

#include "runtime/executive/supervisor.hpp"
#include "sim/experiment/responder_registry.hpp"
#include "sim/plant/scenario_world.hpp"

namespace erm::sim {

RunRecord run_closed_loop(const RunSpec& spec, ErrorModel& model) {
  const Scenario& scenario = *spec.scenario;
  CameraConfig camera;
  camera.draw_poles = spec.camera_sees_poles;
  ScenarioWorld world(scenario, spec.seed, spec.replication, spec.target_speed_kmh, spec.vehicle, camera);
  Simulator& simulator = world.simulator;
  Episode& episode = simulator.episode();
  Autopilot& autopilot = world.autopilot;
  episode.set_end_rule(spec.end_rule);
  if (!spec.camera_sees_obstacle) simulator.hide_obstacle_from_camera();

  const std::uint64_t responder_seed = spec.seed * 1'000'003ULL + spec.replication;
  const WorldContext world_context(episode, autopilot);
  const std::unique_ptr<bo::Responder> responder =
      responder_registry().make(spec.responder, responder_seed, spec.bo, &world_context);
  if (!responder) throw std::runtime_error("unknown responder '" + spec.responder + "' (or an invalid bo configuration)");

  executive::Supervisor supervisor(model, *responder);
  executive::SupervisorConfig config;
  // Test 2 never uses the detector: a threshold no extrapolation reaches.
  config.detector = spec.detector.rule;
  config.detector.ule = spec.trigger == TriggerMode::detector ? spec.ule : detection::kUleNeverFires;
  config.signal = spec.detector.signal;
  config.corridor = spec.detector.corridor;
  config.camera = {camera.horizontal_fov_deg, camera.mount_x_m, camera.mount_y_m, camera.mount_z_m, camera.pitch_deg};
  config.recovery_ticks = 1;
  config.arming = spec.arming;
  if (supervisor.configure(config) != base::Status::ok) throw std::runtime_error("invalid supervisor configuration");

  RunRecord record;
  record.scenario_id = scenario.id;
  record.responder = spec.responder;
  record.target_speed_kmh = spec.target_speed_kmh;
  record.replication = spec.replication;

  record.draw = world.draw;
  const double manual_distance_m =
      spec.manual_trigger_distance_m >= 0.0 ? spec.manual_trigger_distance_m : scenario.manual_trigger_distance_m;

  auto frame = std::make_unique<hal::Image>();
  simulator.render(*frame);
  double response_us = 0.0, monitor_us = 0.0;
  std::uint32_t response_ticks = 0, monitor_ticks = 0;
  while (!episode.done()) {
    // Lockstep: simulated time, the frame and the policy's command both fresh every tick.
    const hal::TimePoint now{hal::kTickPeriod * episode.tick()};
    frame->timestamp = now;
    executive::TickInputs in;
    in.now = now;
    in.frame = frame.get();
    in.policy_action = autopilot.act(episode.vehicle());
    in.policy_timestamp = now;
    in.manual_trigger = spec.trigger == TriggerMode::manual && episode.obstacle_distance().along_lane_m <= manual_distance_m;
    in.vehicle = vehicle_status(episode.vehicle());
    in.vehicle_timestamp = now;
    const auto start = std::chrono::steady_clock::now();
    const executive::TickOutput out = supervisor.tick(in);
    const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
    if (spec.on_tick) spec.on_tick(out, episode);

    const bool responding = out.response_step > 0;
    if (out.response_step == 1) {
      ++record.responses;
      if (!record.triggered) {
        record.triggered = true;
        record.trigger_tick = episode.tick();
      }
      record.last_trigger_distance = episode.obstacle_distance();
      record.response_errors.clear();
    }
    if (responding) {
      record.response_errors.push_back(out.error);
      response_us += us;
      ++response_ticks;
      record.response_tick_us_max = std::max(record.response_tick_us_max, us);
    } else {
      monitor_us += us;
      ++monitor_ticks;
    }
    (void)simulator.step(out.action, responding ? Driver::responder : Driver::policy, *frame);
  }

  const Outcome& outcome = episode.outcome();
  record.success = outcome.success();
  record.end = to_string(outcome.end);
  if (outcome.collision) {
    record.collision_with = to_string(outcome.collision->with);
    record.collision_speed_mps = outcome.collision->speed_mps;
  }
  if (outcome.at_trigger) record.at_trigger = *outcome.at_trigger;
  record.min_clearance_m = outcome.min_clearance_m;
  record.ticks = outcome.ticks;
  if (spec.keep_path) record.path = episode.series();
  if (response_ticks > 0) record.response_tick_us_mean = response_us / response_ticks;
  if (monitor_ticks > 0) record.monitor_tick_us_mean = monitor_us / monitor_ticks;
  return record;
}

}  // namespace erm::sim
