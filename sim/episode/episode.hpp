#pragma once
// One closed-loop run of the simulator at the 20 Hz control rate: the ego car on the town map,
// optionally a scenario's obstacle in its lane, and the events that end or mark the run.
//
// Placement (scenario runs): the obstacle's centre stands at the scenario's location, in the
// forward lane, shifted by the drawn lateral offset and turned by the scenario's yaw. The ego's
// footprint centre starts the drawn start distance behind it along the forward lane, facing
// along the lane, already cruising at the drawn target speed (speed = target, the delivered
// throttle at the value that holds it), as in the paper where the car approaches at speed.
//
// Events, checked at the end of every 50 ms tick on the car's footprint:
// - collision (terminal): the footprint overlaps an obstacle part (boxes; cylinders as discs), a
//   building, a lamp post or a tree trunk. Only the first is recorded, with the speed at the end
//   of the tick it appeared in. At 30 km/h the car moves 0.42 m per tick, so a reported contact
//   may already be up to that deep; nothing can pass through the 4.7 m footprint unseen.
// - kerb strike (not terminal): a footprint corner at |lateral| >= the kerb's inner edge (3.5 m
//   from the centreline).
// - off road (not terminal): a footprint corner beyond the sidewalk's outer edge (5.8 m).
// How a run ends is the EndRule (METHOD.md section 8, D4): a collision ends it as a failure; a
// standstill with the front bumper within 10 m of the obstacle (it stopped in front of it) or
// passing the obstacle ends it as a success at once; a standstill farther out does not end it
// (the policy drives on); still going at the episode's end without passing is a failure, "held
// up". The first campaign's rule (a 1 s standstill anywhere, and the episode's end, both
// successes) stays selectable as EndRule::first_campaign(). Obstacle-free drives end only when
// their time has elapsed.

#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include "hal/types/action.hpp"
#include "sim/episode/episode_setup.hpp"
#include "sim/geometry/oriented_box.hpp"
#include "sim/vehicle/vehicle_model.hpp"
#include "sim/world/road_loop.hpp"

namespace erm::sim {

class TownMap;  // sim/world/town_map.hpp; not included here (see episode_setup.hpp)

// The nominal town, built on first use (~0.2 s) and kept: for callers that cannot include
// town_map.hpp next to scenario.hpp.
const TownMap& nominal_town();

enum class Driver : std::uint8_t { policy,
                                   responder };
enum class HitKind : std::uint8_t { obstacle,
                                    building,
                                    pole,
                                    tree };
// elapsed: an obstacle-free drive's time ran out, or (first-campaign rule) a run's.
enum class EndReason : std::uint8_t { running,
                                      collision,
                                      stopped,
                                      passed,
                                      held_up,
                                      elapsed };

// When a run with an obstacle ends, and whether that is a success (see the file comment).
struct EndRule {
  double standstill_speed_mps = 0.1;  // below this the car stands
  double standstill_s = 0.0;          // standing this long ends the run (0: the first such tick)
  double standstill_gap_m = 10.0;     // ... only with the front bumper this close to the obstacle
  bool passing_ends = true;           // passing the obstacle ends the run as a success
  bool elapsed_is_success = false;    // false: the episode's end without passing is "held up"

  static EndRule paper() noexcept { return {}; }  // D4
  static EndRule first_campaign() noexcept;       // 1 s at < 0.01 m/s anywhere; elapsed = success
};

const char* to_string(HitKind kind) noexcept;
const char* to_string(EndReason reason) noexcept;

struct Collision {
  HitKind with = HitKind::obstacle;
  std::uint32_t tick = 0;  // the tick whose end first showed the overlap (1 = after the first step)
  double time_s = 0.0;
  double speed_mps = 0.0;
};

// Ego to obstacle. centre_m: Euclidean, footprint centre to obstacle centre; along_lane_m: along
// the ego lane, as the scenario files measure (negative once the ego centre is past it);
// bumper_gap_m: the clearance between the footprint and the nearest obstacle part (0 in contact).
struct ObstacleDistance {
  double centre_m = 0.0;
  double along_lane_m = 0.0;
  double bumper_gap_m = 0.0;
};

struct TickRecord {
  std::uint32_t tick = 0;
  double time_s = 0.0;
  Pose2 pose;  // rear axle, after the step
  double speed_mps = 0.0;
  hal::Action action;  // as applied (sanitised)
  Driver driver = Driver::policy;
  double lane_error_m = 0.0;                                     // rear axle from the ego lane's centre, left of +s positive
  double clearance_m = std::numeric_limits<double>::infinity();  // to the obstacle; inf without one
};

struct Outcome {
  EndReason end = EndReason::running;
  bool success() const noexcept {
    return end == EndReason::stopped || end == EndReason::passed || end == EndReason::elapsed;
  }
  std::optional<Collision> collision;
  std::uint32_t ticks = 0;
  std::optional<std::uint32_t> first_kerb_strike_tick;
  std::uint32_t kerb_strike_ticks = 0;  // ticks with a corner on or over the kerb
  std::optional<std::uint32_t> first_off_road_tick;
  double min_clearance_m = std::numeric_limits<double>::infinity();  // over the run; inf without obstacle
  std::optional<ObstacleDistance> at_trigger;
  std::optional<std::uint32_t> trigger_tick;
};

struct StepResult {
  bool done = false;
  bool collided = false;
  bool kerb_strike = false;
  bool off_road = false;
};

// An obstacle-free drive (nominal data, the hour test). The car may start displaced from the
// lane centre and turned from the lane's heading, as after a disturbance: the autopilot then
// brings it back, and the drive shows the views of that recovery (dataset --heading-offset-deg).
struct NominalStart {
  double loop_fraction = 0.0;  // [0, 1): rear axle on the lane centre beside s = fraction * L
  Lane lane = Lane::forward;
  double speed_mps = 0.0;
  double duration_s = 0.0;
  double lateral_offset_m = 0.0;    // to the car's left of the lane centre
  double heading_offset_rad = 0.0;  // counter-clockwise (left) from the lane's heading
};

class Episode {
 public:
  // The map must outlive the episode.
  Episode(const TownMap& map, const EpisodeSetup& setup, const VehicleParams& vehicle = {});
  Episode(const TownMap& map, const NominalStart& start, const VehicleParams& vehicle = {});

  // One 20 Hz tick: sanitise, convert to actuator fractions, advance the car 50 ms, check the
  // events, append to the time series. The first tick driven by the responder marks the
  // trigger (see mark_trigger). After the end, a step changes nothing and reports done.
  StepResult step(const hal::Action& action, Driver driver = Driver::policy);
  // Records the obstacle distance now as the "at trigger" distance (the first call counts).
  void mark_trigger() noexcept;
  // The rule that ends runs with an obstacle (default EndRule::paper()).
  void set_end_rule(const EndRule& rule) noexcept { end_rule_ = rule; }
  const EndRule& end_rule() const noexcept { return end_rule_; }

  bool done() const noexcept { return outcome_.end != EndReason::running; }
  const Outcome& outcome() const noexcept { return outcome_; }
  const std::vector<TickRecord>& series() const noexcept { return series_; }

  const RoadLoop& road() const noexcept;
  const TownMap& map() const noexcept { return *map_; }
  const VehicleModel& model() const noexcept { return model_; }
  const VehicleState& vehicle() const noexcept { return state_; }
  OrientedBox2 footprint() const noexcept { return model_.footprint(state_.pose); }
  Lane lane() const noexcept { return lane_; }
  double target_speed_mps() const noexcept { return target_speed_mps_; }
  std::uint32_t tick() const noexcept { return tick_; }
  double time_s() const noexcept { return tick_ * kControlPeriod_s; }
  double duration_s() const noexcept { return duration_s_; }

  bool has_obstacle() const noexcept { return !obstacle_.empty(); }
  // World-frame parts, for the renderer and plots; empty without an obstacle.
  const std::vector<ObstacleBody>& obstacle_parts() const noexcept { return obstacle_; }
  Pose2 obstacle_pose() const noexcept { return obstacle_pose_; }
  double obstacle_s_m() const noexcept { return obstacle_s_m_; }
  const EpisodeSetup* setup() const noexcept { return has_obstacle() ? &setup_ : nullptr; }
  // Precondition: has_obstacle().
  ObstacleDistance obstacle_distance() const noexcept;

 private:
  std::optional<HitKind> first_hit(const OrientedBox2& box) const noexcept;
  double obstacle_clearance(const OrientedBox2& box) const noexcept;
  double lane_lateral_m() const noexcept;
  EndReason end_of_tick(double clearance_m) const noexcept;

  const TownMap* map_;
  VehicleModel model_;
  VehicleState state_;
  Lane lane_ = Lane::forward;
  double target_speed_mps_ = 0.0;
  double duration_s_ = 0.0;
  std::uint32_t tick_ = 0;
  std::uint32_t stopped_ticks_ = 0;
  EndRule end_rule_{};
  EpisodeSetup setup_;
  std::vector<ObstacleBody> obstacle_;
  Pose2 obstacle_pose_;
  double obstacle_s_m_ = 0.0;
  double passed_at_m_ = 0.0;  // along-lane distance (negative) beyond which the car has passed
  Outcome outcome_;
  std::vector<TickRecord> series_;
};

}  // namespace erm::sim
