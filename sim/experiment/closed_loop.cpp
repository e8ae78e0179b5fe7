#include "sim/experiment/closed_loop.hpp"

#include <chrono>
#include <limits>
#include <stdexcept>

#include "algorithms/bo/baseline_responders.hpp"
#include "algorithms/bo/gp_ucb_responder.hpp"
#include "algorithms/detection/emergency_detector.hpp"
#include "hal/base/ring_buffer.hpp"
#include "sim/autopilot/autopilot.hpp"
#include "sim/episode/episode_setup.hpp"
#include "sim/experiment/swerve_responder.hpp"
#include "sim/render/lighting.hpp"
#include "sim/simulator/simulator.hpp"
#include "sim/world/town_map.hpp"

namespace erm::sim {

std::unique_ptr<bo::Responder> make_responder(const std::string& name, std::uint64_t seed) {
  if (name == "bo") {
    bo::ResponderConfig config;
    config.seed = seed;
    auto responder = std::make_unique<bo::GpUcbResponder>();
    (void)responder->configure(config);  // the defaults with a seed: valid
    return responder;
  }
  if (name == "random") return std::make_unique<bo::RandomResponder>(seed);
  if (name == "none") return std::make_unique<bo::NoActionResponder>();
  if (name == "brake") return std::make_unique<bo::FullBrakeResponder>();
  return nullptr;
}

RunRecord run_closed_loop(const RunSpec& spec, ErrorModel& model) {
  const Scenario& scenario = *spec.scenario;
  ScenarioDraw draw = sim::draw(scenario, spec.seed, spec.replication);
  // The drawn speed offset applies around this run's target (Test 2 runs the same draws at 30).
  draw.speed_kmh = spec.target_speed_kmh + draw.speed_offset_kmh;
  const TownMap& map = nominal_town();
  const VehicleParams vehicle;
  Simulator simulator(Episode(map, make_setup(scenario, draw), vehicle), CameraConfig{},
                      make_lighting(draw.sun_elevation_deg, draw.sun_azimuth_deg, draw.brightness, draw.haze),
                      draw.noise_seed);
  Episode& episode = simulator.episode();
  Autopilot autopilot(map.road(), vehicle, Lane::forward, episode.target_speed_mps());

  const std::uint64_t responder_seed = spec.seed * 1'000'003ULL + spec.replication;
  std::unique_ptr<bo::Responder> responder = spec.responder == "swerve"
                                                 ? std::make_unique<SwerveResponder>(episode, autopilot)
                                                 : make_responder(spec.responder, responder_seed);
  if (!responder) throw std::runtime_error("unknown responder '" + spec.responder + "'");

  detection::DetectorConfig detector_config;
  detector_config.ule = spec.ule;
  detection::EmergencyDetector detector;
  (void)detector.configure(detector_config);
  base::RingBuffer<double, 14> recent;  // the detector's window (M = 15) before the trigger tick

  RunRecord record;
  record.scenario_id = scenario.id;
  record.responder = spec.responder;
  record.target_speed_kmh = spec.target_speed_kmh;
  record.replication = spec.replication;

  auto frame = std::make_unique<hal::Image>();
  simulator.render(*frame);
  std::size_t response_step = 0;  // 0: monitoring; 1..N: responding
  constexpr std::size_t kSteps = bo::kMaxResponseSteps;
  double responder_us_total = 0.0;
  while (!episode.done()) {
    const base::Result<double> e = model.error(*frame);
    const double error = e.ok() ? e.value() : std::numeric_limits<double>::quiet_NaN();
    const hal::Action policy = autopilot.act(episode.vehicle());
    if (response_step == 0) {
      const bool manual = spec.trigger == TriggerMode::manual &&
                          episode.obstacle_distance().along_lane_m <= scenario.manual_trigger_distance_m;
      bool fired = false;
      if (spec.trigger == TriggerMode::detector) {
        const auto d = detector.step(error);
        fired = d.ok() && d.value().fired;
      }
      if ((fired || manual) && !(manual && record.triggered)) {
        std::vector<double> before;
        for (std::size_t k = 0; k < recent.size(); ++k) before.push_back(recent[k]);
        responder->begin(before);
        response_step = 1;
        ++record.responses;
        if (!record.triggered) {
          record.triggered = true;
          record.trigger_tick = episode.tick();
        }
        record.last_trigger_distance = episode.obstacle_distance();
        record.response_errors.clear();
      } else {
        (void)recent.push(error);
      }
    }
    hal::Action action = policy;
    Driver driver = Driver::policy;
    if (response_step >= 1 && response_step <= kSteps) {
      const auto start = std::chrono::steady_clock::now();
      const bo::ResponseStep step = responder->step(error, policy);
      const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
      responder_us_total += us;
      record.responder_step_us_max = std::max(record.responder_step_us_max, us);
      record.response_errors.push_back(error);
      action = step.action;
      driver = Driver::responder;
      if (++response_step > kSteps) {
        // Re-arm: the detector's window is cleared and must refill (M ticks) before it can fire
        // again, so the rise that started this response cannot restart it at once.
        response_step = 0;
        (void)detector.configure(detector_config);
        recent.clear();
      }
    }
    (void)simulator.step(action, driver, *frame);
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
  if (!record.response_errors.empty())
    record.responder_step_us_mean = responder_us_total / static_cast<double>(record.response_errors.size());
  return record;
}

}  // namespace erm::sim
