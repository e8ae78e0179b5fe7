#pragma once
// One closed-loop run of the paper's experiment (METHOD.md section 7): the autopilot (the
// trained policy's stand-in) drives a scenario, and the firmware's own tick
// (executive::Supervisor: camera frame -> VAE -> e_t -> detector -> responder or policy) decides
// every action, in lockstep with the simulator (simulated time, 50 ms per tick). At a trigger a
// responder owns the actuators for N = 30 ticks, then the autopilot again until the episode ends.
//
//   Test 1 (20 km/h): the detector triggers (ULe of the scenario's location).
//   Test 2 (30 km/h): the trigger is manual, at the scenario's manual trigger distance (along the
//                     lane, centre to centre), the same place for every responder.
//
// After a response the detector re-arms (the supervisor's rule: its window cleared, M ticks to
// refill) and may trigger again; the manual trigger fires once. `at_trigger` is the first
// trigger's distance, `last_trigger_distance` the last one's. The supervisor recovers from its
// start-up failsafe on the first healthy tick (recovery_ticks = 1): the run starts monitoring.

#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "algorithms/bo/gp_ucb_responder.hpp"
#include "algorithms/bo/responder.hpp"
#include "runtime/executive/detector_arming.hpp"
#include "runtime/executive/observation_model.hpp"
#include "runtime/executive/supervisor_config.hpp"
#include "runtime/executive/tick_io.hpp"
#include "sim/episode/episode.hpp"
#include "sim/scenario/scenario.hpp"
#include "sim/vehicle/vehicle_params.hpp"

namespace erm::sim {

// e_t of a camera frame: the float or the int8 VAE (runtime/host/model_io/observation_loader.hpp), or a test's fake.
using ErrorModel = executive::ObservationModel;

enum class TriggerMode : std::uint8_t { detector,
                                        manual };

// The detector beyond its threshold (issue 28): its rule and the signal it watches. The default
// is the paper's rule on the whole frame; `rule.ule` is ignored (RunSpec::ule is the location's).
struct DetectorSetup {
  detection::DetectorConfig rule{};
  executive::DetectorSignal signal = executive::DetectorSignal::whole_frame;
  detection::CorridorConfig corridor{};
};

struct RunSpec {
  const Scenario* scenario = nullptr;
  std::uint64_t seed = 1;
  std::uint32_t replication = 0;
  double target_speed_kmh = 20.0;
  TriggerMode trigger = TriggerMode::detector;
  double ule = 0.0;          // detector threshold (Test 1)
  DetectorSetup detector{};  // the rule and signal ULe applies to
  std::string responder;     // a name of sim::responder_registry(), e.g. bo
  bo::ResponderConfig bo{};  // the GP-UCB responder's settings (its seed is set per run)
  // Test 2's trigger, along the lane, centre to centre; negative: the scenario file's. Another
  // distance is a sensitivity study, not the paper's protocol.
  double manual_trigger_distance_m = -1.0;
  // How the run ends (METHOD.md section 8, D4); EndRule::first_campaign() is a sensitivity study.
  EndRule end_rule = EndRule::paper();
  // When the detector may fire (runtime/executive/detector_arming.hpp); require_steady = false
  // (armed whenever the window is full) is the first campaign's rule.
  executive::ArmingConfig arming{};
  // The car; another plant (with_instant_actuators) is a sensitivity study, not the paper's.
  VehicleParams vehicle{};
  // false: the camera does not see the obstacle (Simulator::hide_obstacle_from_camera), a study
  // of what the obstacle adds to the error-rate; the run's physics are unchanged.
  bool camera_sees_obstacle = true;
  // false: the camera leaves the lamp posts out (CameraConfig::draw_poles), a study of what they
  // do to the detector's false alarms; the car still collides with them.
  bool camera_sees_poles = true;
  bool keep_path = false;  // copy the episode's time series into RunRecord::path (for plots)
  // Called after every tick with the supervisor's output and the episode before its step (the
  // detector study records its series so: drive_series.hpp).
  std::function<void(const executive::TickOutput&, const Episode&)> on_tick;
};

struct RunRecord {
  int scenario_id = 0;
  std::string responder;
  double target_speed_kmh = 0.0;
  std::uint32_t replication = 0;
  bool success = false;
  std::string end;             // stopped, passed, held_up, collision (elapsed: first-campaign rule)
  std::string collision_with;  // when end == collision
  double collision_speed_mps = 0.0;
  bool triggered = false;
  int responses = 0;
  std::uint32_t trigger_tick = 0;  // the first trigger
  ObstacleDistance at_trigger{};   // the episode's, at the first trigger
  ObstacleDistance last_trigger_distance{};
  double min_clearance_m = 0.0;
  std::vector<double> response_errors;  // e_t at steps 1..N of the last response
  // Wall time of the supervisor's tick (VAE + detector + responder), mean over the response
  // ticks and over the monitoring ticks: the difference is the responder's step.
  double response_tick_us_mean = 0.0, monitor_tick_us_mean = 0.0, response_tick_us_max = 0.0;
  std::uint32_t ticks = 0;
  ScenarioDraw draw;             // where the obstacle stood, the lighting (for plots)
  std::vector<TickRecord> path;  // only with RunSpec::keep_path
};

// Runs `spec` to the end. The responder: spec.responder of sim::responder_registry(), made
// here with the run's world. Throws std::runtime_error for an unknown name.
RunRecord run_closed_loop(const RunSpec& spec, ErrorModel& model);

}  // namespace erm::sim
