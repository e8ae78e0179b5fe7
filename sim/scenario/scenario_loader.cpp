#include "sim/scenario/scenario.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <map>

#include "hal/base/message_text.hpp"
#include "runtime/host/cli/json_value.hpp"

namespace erm::sim {
namespace {

using cli::JsonField;

// Half the 3.5 m lane: an obstacle centre further out would not be in the ego lane.
constexpr double kHalfLane_m = 1.75;

using base::format_number;

std::string non_empty_string(const JsonField& f) {
  const std::string& s = f.as_string();
  if (s.empty()) f.fail("must not be empty");
  return s;
}

// An obstacle type is a label in reports and file names: lower-case words joined by '_'.
std::string type_label(const JsonField& f) {
  const std::string s = non_empty_string(f);
  const bool ok = std::all_of(s.begin(), s.end(), [](char c) { return (c >= 'a' && c <= 'z') || c == '_'; });
  if (!ok) f.fail("must be lower-case letters and '_', got '" + s + "'");
  return s;
}

Vec3 vec3_in(const JsonField& f, Vec3 min, Vec3 max) {
  f.expect_size(3);
  return {f.index(0).number_in(min.x, max.x), f.index(1).number_in(min.y, max.y), f.index(2).number_in(min.z, max.z)};
}

Range range_in(const JsonField& f, double min, double max) {
  f.expect_size(2);
  const Range r{f.index(0).number_in(min, max), f.index(1).number_in(min, max)};
  if (r.lo > r.hi) f.fail("lo must not exceed hi, got [" + format_number(r.lo) + ", " + format_number(r.hi) + "]");
  return r;
}

Rgb colour(const JsonField& f) {
  f.expect_size(3);
  const auto channel = [&](std::size_t i) { return static_cast<std::uint8_t>(f.index(i).integer_in(0, 255)); };
  return {channel(0), channel(1), channel(2)};
}

// Offsets reach 10 m from the reference point and never below the ground.
Vec3 part_offset(const JsonField& f) { return vec3_in(f, {-10.0, -10.0, 0.0}, {10.0, 10.0, 10.0}); }

ObstaclePart part(const JsonField& f) {
  f.allow_only({"box", "cylinder", "colour_rgb"});
  const auto box = f.find("box");
  const auto cylinder = f.find("cylinder");
  if (box.has_value() == cylinder.has_value()) f.fail("expected exactly one of 'box' or 'cylinder'");
  ObstaclePart p;
  if (box) {
    box->allow_only({"size_m", "offset_m"});
    p.shape = BoxShape{vec3_in(box->at("size_m"), {0.01, 0.01, 0.01}, {20.0, 20.0, 20.0})};
    p.offset_m = part_offset(box->at("offset_m"));
  } else {
    cylinder->allow_only({"radius_m", "height_m", "offset_m"});
    p.shape = CylinderShape{cylinder->at("radius_m").number_in(0.005, 10.0), cylinder->at("height_m").number_in(0.01, 20.0)};
    p.offset_m = part_offset(cylinder->at("offset_m"));
  }
  p.colour = colour(f.at("colour_rgb"));
  return p;
}

Obstacle obstacle(const JsonField& f) {
  f.allow_only({"type", "lateral_offset_m", "yaw_deg", "parts"});
  Obstacle o;
  o.type = type_label(f.at("type"));
  o.lateral_offset_m = f.at("lateral_offset_m").number_in(-kHalfLane_m, kHalfLane_m);
  o.yaw_deg = f.at("yaw_deg").number_in(-180.0, 180.0);
  const JsonField parts = f.at("parts");
  if (parts.size() == 0) parts.fail("must have at least one part");
  if (parts.size() > kMaxObstacleParts) {
    parts.fail("at most " + std::to_string(kMaxObstacleParts) + " parts, got " + std::to_string(parts.size()));
  }
  for (const JsonField& p : parts.elements()) o.parts.push_back(part(p));
  return o;
}

Randomisation randomisation(const JsonField& f) {
  f.allow_only({"start_distance_m", "lateral_offset_m", "speed_kmh", "sun_elevation_deg", "sun_azimuth_deg",
                "brightness", "haze"});
  Randomisation r;
  r.start_distance_m = range_in(f.at("start_distance_m"), -100.0, 100.0);
  r.lateral_offset_m = range_in(f.at("lateral_offset_m"), -kHalfLane_m, kHalfLane_m);
  r.speed_kmh = range_in(f.at("speed_kmh"), -20.0, 20.0);
  r.sun_elevation_deg = range_in(f.at("sun_elevation_deg"), 0.0, 90.0);
  r.sun_azimuth_deg = range_in(f.at("sun_azimuth_deg"), -360.0, 360.0);
  r.brightness = range_in(f.at("brightness"), 0.1, 2.0);
  r.haze = range_in(f.at("haze"), 0.0, 0.9);
  const JsonField azimuth = f.at("sun_azimuth_deg");
  if (r.sun_azimuth_deg.hi - r.sun_azimuth_deg.lo > 360.0) azimuth.fail("must span at most 360 degrees");
  return r;
}

// The relations between fields: each names the field a reader would change.
void check_relations(const Scenario& s, const JsonField& root) {
  const Randomisation& r = s.randomisation;
  const JsonField rand = root.at("randomisation");
  const double lateral_lo = s.obstacle.lateral_offset_m + r.lateral_offset_m.lo;
  const double lateral_hi = s.obstacle.lateral_offset_m + r.lateral_offset_m.hi;
  if (lateral_lo < -kHalfLane_m || lateral_hi > kHalfLane_m) {
    rand.at("lateral_offset_m")
        .fail("the drawn offset reaches [" + format_number(lateral_lo) + ", " + format_number(lateral_hi) +
              "] m, outside the lane [-1.75, 1.75]");
  }
  const double nearest_start_m = s.ego.start_distance_m + r.start_distance_m.lo;
  if (nearest_start_m <= s.manual_trigger_distance_m) {
    rand.at("start_distance_m")
        .fail("the nearest start, " + format_number(nearest_start_m) + " m, is not beyond manual_trigger_distance_m (" +
              format_number(s.manual_trigger_distance_m) + " m)");
  }
  const double slowest_kmh = s.ego.target_speed_kmh + r.speed_kmh.lo;
  if (slowest_kmh < 1.0) {
    rand.at("speed_kmh").fail("the slowest drawn speed, " + format_number(slowest_kmh) + " km/h, is below 1 km/h");
  }
  // A run that cannot reach the obstacle even without a response would count as a success.
  const double farthest_start_m = s.ego.start_distance_m + r.start_distance_m.hi;
  const double needed_s = farthest_start_m / (slowest_kmh / 3.6);
  if (s.episode_s < needed_s) {
    root.at("episode_s")
        .fail("too short: the farthest start, " + format_number(farthest_start_m) + " m at " +
              format_number(slowest_kmh) + " km/h, needs " + format_number(std::ceil(needed_s)) + " s");
  }
}

Scenario parse(const cli::JsonValue& document, const std::string& path) {
  const JsonField root(document, path);
  // The format first: a file of another format would otherwise fail on its first odd field.
  const JsonField format = root.at("format");
  if (format.as_string() != kScenarioFormat) {
    format.fail("unknown format '" + format.as_string() + "' (expected '" + kScenarioFormat + "')");
  }
  root.allow_only({"format", "id", "name", "location", "obstacle", "ego", "manual_trigger_distance_m",
                   "randomisation", "episode_s", "paper"});
  Scenario s;
  s.source = path;
  s.id = static_cast<int>(root.at("id").integer_in(1, 999));
  s.name = non_empty_string(root.at("name"));
  const JsonField location = root.at("location");
  const std::string& l = location.as_string();
  if (l.size() != 1 || l[0] < 'A' || l[0] > 'E') location.fail("must be one of 'A'..'E', got '" + l + "'");
  s.location = l[0];
  s.obstacle = obstacle(root.at("obstacle"));

  const JsonField ego = root.at("ego");
  ego.allow_only({"start_distance_m", "target_speed_kmh"});
  s.ego.start_distance_m = ego.at("start_distance_m").number_in(5.0, 1000.0);
  if (const auto speed = ego.find("target_speed_kmh")) s.ego.target_speed_kmh = speed->number_in(1.0, 60.0);

  s.manual_trigger_distance_m = root.at("manual_trigger_distance_m").number_in(1.0, 100.0);
  s.randomisation = randomisation(root.at("randomisation"));
  s.episode_s = root.at("episode_s").number_in(1.0, 600.0);

  const JsonField paper = root.at("paper");
  paper.allow_only({"ule", "replications_20kmh", "replications_30kmh", "success_pct"});
  s.paper.ule = paper.at("ule").number_in(0.0, 12288.0);  // e_t's range (METHOD.md D1)
  s.paper.replications_20kmh = static_cast<int>(paper.at("replications_20kmh").integer_in(1, 10000));
  s.paper.replications_30kmh = static_cast<int>(paper.at("replications_30kmh").integer_in(1, 10000));
  const JsonField success = paper.at("success_pct");
  success.allow_only({"bo_20kmh", "random_20kmh", "bo_30kmh", "random_30kmh"});
  s.paper.bo_20kmh_pct = success.at("bo_20kmh").number_in(0.0, 100.0);
  s.paper.random_20kmh_pct = success.at("random_20kmh").number_in(0.0, 100.0);
  s.paper.bo_30kmh_pct = success.at("bo_30kmh").number_in(0.0, 100.0);
  s.paper.random_30kmh_pct = success.at("random_30kmh").number_in(0.0, 100.0);

  check_relations(s, root);
  return s;
}

}  // namespace

Scenario load_scenario(const std::string& path) { return parse(cli::read_json_file(path), path); }

std::vector<Scenario> load_suite(const std::string& directory) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(directory, ec)) throw cli::InputError(directory + ": not a directory");
  std::vector<std::string> paths;
  for (const auto& entry : fs::directory_iterator(directory)) {
    const std::string name = entry.path().filename().string();
    if (entry.is_regular_file() && name.starts_with("scenario_") && name.ends_with(".json")) {
      paths.push_back(entry.path().string());
    }
  }
  if (paths.empty()) throw cli::InputError(directory + ": no scenario_*.json files");
  // Directory order is the file system's: sort the paths so the first of two duplicates named
  // in the message does not depend on it.
  std::sort(paths.begin(), paths.end());
  std::vector<Scenario> suite;
  std::map<int, std::string> seen;
  for (const std::string& path : paths) {
    Scenario s = load_scenario(path);
    const auto [it, inserted] = seen.emplace(s.id, path);
    if (!inserted) throw cli::InputError(path + ": id: " + std::to_string(s.id) + " is also the id of " + it->second);
    suite.push_back(std::move(s));
  }
  std::sort(suite.begin(), suite.end(), [](const Scenario& a, const Scenario& b) { return a.id < b.id; });
  return suite;
}

}  // namespace erm::sim
