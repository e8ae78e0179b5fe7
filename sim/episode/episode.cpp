// The only file of the episode module that sees the town map (see episode_setup.hpp).
#include "sim/episode/episode.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <span>

#include "sim/autopilot/autopilot.hpp"
#include "sim/episode/lane_distance.hpp"
#include "sim/geometry/circle.hpp"
#include "sim/world/cross_section.hpp"
#include "sim/world/town_map.hpp"

namespace erm::sim {

namespace {
// More static objects than this within reach of the footprint would be a map bug; the index
// reports it and the check then sees the first 64 only.
constexpr std::size_t kMaxNearbyObjects = 64;

double lane_centre_lateral_m(Lane lane) noexcept {
  return lane == Lane::forward ? -cross_section::kLaneCentre_m : cross_section::kLaneCentre_m;
}

ObstacleBody to_world(const ObstacleBody& local, const Pose2& pose) noexcept {
  ObstacleBody world = local;
  if (local.is_cylinder) {
    world.cylinder.centre = pose.to_world(local.cylinder.centre);
  } else {
    world.box.footprint.centre = pose.to_world(local.box.footprint.centre);
    world.box.footprint.yaw_rad = wrap_angle(pose.yaw_rad + local.box.footprint.yaw_rad);
  }
  return world;
}

// The farthest any part of the obstacle reaches from its centre on the ground plane.
double obstacle_radius_m(const std::vector<ObstacleBody>& parts) noexcept {
  double radius_m = 0.0;
  for (const ObstacleBody& part : parts) {
    if (part.is_cylinder) {
      radius_m = std::max(radius_m, norm(part.cylinder.centre) + part.cylinder.radius_m);
    } else {
      for (const Vec2& corner : part.box.footprint.corners()) radius_m = std::max(radius_m, norm(corner));
    }
  }
  return radius_m;
}

double signed_gap(const OrientedBox2& footprint, const ObstacleBody& part) noexcept {
  return part.is_cylinder
             ? signed_distance(footprint, Circle2{part.cylinder.centre, part.cylinder.radius_m})
             : signed_distance(footprint, part.box.footprint);
}
}  // namespace

const TownMap& nominal_town() {
  static const TownMap map;
  return map;
}

const char* to_string(HitKind kind) noexcept {
  switch (kind) {
    case HitKind::obstacle: return "obstacle";
    case HitKind::building: return "building";
    case HitKind::pole: return "pole";
    case HitKind::tree: return "tree";
  }
  return "?";
}

const char* to_string(EndReason reason) noexcept {
  switch (reason) {
    case EndReason::running: return "running";
    case EndReason::collision: return "collision";
    case EndReason::stopped: return "stopped";
    case EndReason::passed: return "passed";
    case EndReason::held_up: return "held_up";
    case EndReason::elapsed: return "elapsed";
  }
  return "?";
}

EndRule EndRule::first_campaign() noexcept {
  EndRule rule;
  rule.standstill_speed_mps = 0.01;
  rule.standstill_s = 1.0;
  rule.standstill_gap_m = std::numeric_limits<double>::infinity();
  rule.passing_ends = false;
  rule.elapsed_is_success = true;
  return rule;
}

Episode::Episode(const TownMap& map, const EpisodeSetup& setup, const VehicleParams& vehicle)
    : map_(&map), model_(vehicle), target_speed_mps_(setup.target_speed_mps),
      duration_s_(setup.episode_s), setup_(setup) {
  const RoadLoop& loop = map.road();
  const std::optional<Location> location = map.location(setup.location);
  obstacle_s_m_ = location ? location->s_m : 0.0;  // the loader admits only A..E

  const double obstacle_lateral_m = lane_centre_lateral_m(lane_) + setup.obstacle_lateral_offset_m;
  const Pose2 road_pose = loop.pose_at(obstacle_s_m_);
  const Vec2 obstacle_centre = loop.offset_point(obstacle_s_m_, obstacle_lateral_m);
  obstacle_pose_ = {obstacle_centre.x, obstacle_centre.y,
                    wrap_angle(road_pose.yaw_rad + setup.obstacle_yaw_rad)};
  for (const ObstacleBody& part : setup.obstacle_parts) obstacle_.push_back(to_world(part, obstacle_pose_));
  // Passed: the ego centre is farther beyond the obstacle's centre than half the car plus the
  // obstacle's radius, so no part of the footprint can still reach any part of the obstacle.
  passed_at_m_ = -(0.5 * vehicle.length_m + obstacle_radius_m(setup.obstacle_parts));

  // The footprint centre on the lane centre, the rear axle behind it along the lane's heading.
  const double ego_s_m =
      s_behind(loop, obstacle_s_m_, setup.start_distance_m, lane_centre_lateral_m(lane_));
  const Pose2 centre = loop.lane_pose(ego_s_m, lane_);
  const double axle_to_centre_m = 0.5 * vehicle.length_m - vehicle.rear_overhang_m;
  state_.pose = {centre.x_m - axle_to_centre_m * std::cos(centre.yaw_rad),
                 centre.y_m - axle_to_centre_m * std::sin(centre.yaw_rad), centre.yaw_rad};
  state_.speed_mps = setup.target_speed_mps;
  state_.throttle = cruise_throttle(vehicle, state_.speed_mps);
  outcome_.min_clearance_m = obstacle_clearance(footprint());
  series_.reserve(static_cast<std::size_t>(std::ceil(duration_s_ / kControlPeriod_s)) + 1);
}

Episode::Episode(const TownMap& map, const NominalStart& start, const VehicleParams& vehicle)
    : map_(&map), model_(vehicle), lane_(start.lane), target_speed_mps_(start.speed_mps),
      duration_s_(start.duration_s) {
  const Pose2 on_lane = map.road().lane_pose(start.loop_fraction * map.road().length_m(), start.lane);
  const Vec2 displaced = on_lane.to_world({0.0, start.lateral_offset_m});
  state_.pose = {displaced.x, displaced.y, wrap_angle(on_lane.yaw_rad + start.heading_offset_rad)};
  state_.speed_mps = start.speed_mps;
  state_.throttle = cruise_throttle(vehicle, state_.speed_mps);
  series_.reserve(static_cast<std::size_t>(std::ceil(duration_s_ / kControlPeriod_s)) + 1);
}

const RoadLoop& Episode::road() const noexcept { return map_->road(); }

double Episode::lane_lateral_m() const noexcept {
  return map_->road().locate(state_.pose.position()).lateral_m - lane_centre_lateral_m(lane_);
}

double Episode::obstacle_clearance(const OrientedBox2& box) const noexcept {
  double gap_m = std::numeric_limits<double>::infinity();
  for (const ObstacleBody& part : obstacle_) gap_m = std::min(gap_m, signed_gap(box, part));
  return std::max(gap_m, 0.0);
}

ObstacleDistance Episode::obstacle_distance() const noexcept {
  const OrientedBox2 box = footprint();
  const RoadLoop& loop = map_->road();
  const double lateral_m = lane_centre_lateral_m(lane_);
  // Ahead of the ego when within half a loop forward, otherwise behind it.
  const double ego_s_m = loop.locate(box.centre).s_m;
  double along_m = lane_length_between(loop, ego_s_m, obstacle_s_m_, lateral_m);
  if (loop.wrap_s(obstacle_s_m_ - ego_s_m) > 0.5 * loop.length_m()) {
    along_m = -lane_length_between(loop, obstacle_s_m_, ego_s_m, lateral_m);
  }
  return {norm(box.centre - obstacle_pose_.position()), along_m, obstacle_clearance(box)};
}

std::optional<HitKind> Episode::first_hit(const OrientedBox2& box) const noexcept {
  for (const ObstacleBody& part : obstacle_) {
    if (signed_gap(box, part) <= 0.0) return HitKind::obstacle;
  }
  std::array<ObjectRef, kMaxNearbyObjects> nearby;
  const std::size_t found = std::min(map_->objects_near(box, 0.0, nearby), nearby.size());
  for (std::size_t i = 0; i < found; ++i) {
    const ObjectRef ref = nearby[i];
    switch (ref.kind) {
      case ObjectKind::building:
        if (overlaps(box, map_->buildings()[ref.index].box.footprint)) return HitKind::building;
        break;
      case ObjectKind::pole: {
        const Cylinder3& pole = map_->poles()[ref.index].cylinder;
        if (overlaps(box, Circle2{pole.centre, pole.radius_m})) return HitKind::pole;
        break;
      }
      case ObjectKind::tree: {
        // The trunk: the crown is above the car's roof.
        const Cylinder3& trunk = map_->trees()[ref.index].trunk;
        if (overlaps(box, Circle2{trunk.centre, trunk.radius_m})) return HitKind::tree;
        break;
      }
    }
  }
  return std::nullopt;
}

EndReason Episode::end_of_tick(double clearance_m) const noexcept {
  const bool time_up = time_s() >= duration_s_ - 1e-9;
  if (!has_obstacle()) return time_up ? EndReason::elapsed : EndReason::running;
  const bool stood_long_enough = stopped_ticks_ > 0 && stopped_ticks_ * kControlPeriod_s >= end_rule_.standstill_s - 1e-9;
  if (stood_long_enough && clearance_m <= end_rule_.standstill_gap_m) return EndReason::stopped;
  if (end_rule_.passing_ends && obstacle_distance().along_lane_m < passed_at_m_) return EndReason::passed;
  if (time_up) return end_rule_.elapsed_is_success ? EndReason::elapsed : EndReason::held_up;
  return EndReason::running;
}

void Episode::mark_trigger() noexcept {
  if (outcome_.trigger_tick || !has_obstacle()) return;
  outcome_.trigger_tick = tick_;
  outcome_.at_trigger = obstacle_distance();
}

StepResult Episode::step(const hal::Action& action, Driver driver) {
  StepResult result;
  if (done()) {
    result.done = true;
    return result;
  }
  if (driver == Driver::responder) mark_trigger();

  const hal::Action applied = hal::sanitize(action);
  model_.step(state_, hal::to_actuator_command(applied));
  ++tick_;
  outcome_.ticks = tick_;

  const OrientedBox2 box = footprint();
  const double clearance_m = obstacle_clearance(box);
  outcome_.min_clearance_m = std::min(outcome_.min_clearance_m, clearance_m);

  if (const std::optional<HitKind> hit = first_hit(box)) {
    outcome_.collision = Collision{*hit, tick_, time_s(), state_.speed_mps};
    outcome_.end = EndReason::collision;
    result.collided = true;
  }

  double max_corner_lateral_m = 0.0;
  for (const Vec2& corner : box.corners()) {
    max_corner_lateral_m =
        std::max(max_corner_lateral_m, std::abs(map_->road().locate(corner).lateral_m));
  }
  result.kerb_strike = max_corner_lateral_m >= cross_section::kCarriagewayHalfWidth_m;
  result.off_road = max_corner_lateral_m > cross_section::kSidewalkOuter_m;
  if (result.kerb_strike) {
    ++outcome_.kerb_strike_ticks;
    if (!outcome_.first_kerb_strike_tick) outcome_.first_kerb_strike_tick = tick_;
  }
  if (result.off_road && !outcome_.first_off_road_tick) outcome_.first_off_road_tick = tick_;

  stopped_ticks_ = state_.speed_mps < end_rule_.standstill_speed_mps ? stopped_ticks_ + 1 : 0;
  if (!done()) outcome_.end = end_of_tick(clearance_m);

  series_.push_back({tick_, time_s(), state_.pose, state_.speed_mps, applied, driver,
                     lane_lateral_m(), clearance_m});
  result.done = done();
  return result;
}

}  // namespace erm::sim
