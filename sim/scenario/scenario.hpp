#pragma once
// One unforeseen-obstacle scenario (issue 4, METHOD.md §7) as loaded from its data file, and
// the seeded draw of the values that vary from run to run. The file format is documented
// field by field in sim/scenarios/README.md; the shape of the obstacle is data (a list of
// boxes and cylinders), so a new scenario needs only a new file.
//
// Host-side: loading allocates and throws cli::InputError with one line naming the file, the
// field and the problem, e.g. "scenario_1.json: obstacle.parts[2].box.size_m[1]: must be in
// [0.01, 20], got 35".

#include <cstddef>
#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include "sim/geometry/vec.hpp"
#include "sim/world/colour.hpp"

namespace erm::sim {

inline constexpr const char* kScenarioFormat = "erm-scenario/1";

// At most this many primitives per obstacle: the renderer tests every part for every ray.
inline constexpr std::size_t kMaxObstacleParts = 32;

// Colours are the world's Rgb (sim/world/colour.hpp), so obstacles and the town share one type.

// An axis-aligned box in the obstacle's frame: size_m = {length (x), width (y), height (z)}.
struct BoxShape {
  Vec3 size_m;
};

// A vertical cylinder (axis along the obstacle's z).
struct CylinderShape {
  double radius_m = 0.0;
  double height_m = 0.0;
};

// One primitive of an obstacle. offset_m is the centre of the part's base (its bottom face) in
// the obstacle's frame: x forward, y left, z up from the obstacle's reference point, which is
// the centre of its footprint on the ground. So a part standing on the road has offset z = 0.
struct ObstaclePart {
  std::variant<BoxShape, CylinderShape> shape;
  Vec3 offset_m;
  Rgb colour;
};

// A closed interval [lo, hi], lo <= hi.
struct Range {
  double lo = 0.0;
  double hi = 0.0;
};

struct Obstacle {
  std::string type;               // e.g. "car", "atm": a label for people and reports
  double lateral_offset_m = 0.0;  // from the ego lane's centre, left positive
  double yaw_deg = 0.0;           // the obstacle's x axis against the +s road direction, ccw
  std::vector<ObstaclePart> parts;
};

struct EgoStart {
  double start_distance_m = 0.0;   // along the ego lane, back from the obstacle's centre
  double target_speed_kmh = 20.0;  // the autopilot's set speed (Test 1)
};

// What varies between replications. start_distance_m, lateral_offset_m and speed_kmh are
// offsets added to the nominal values above; the lighting ranges are absolute.
struct Randomisation {
  Range start_distance_m;
  Range lateral_offset_m;
  Range speed_kmh;
  Range sun_elevation_deg;  // above the horizon
  Range sun_azimuth_deg;    // counter-clockwise from the map's +x axis; may extend below 0
  Range brightness;         // multiplies the sunlight; 1 = nominal
  Range haze;               // fraction of light lost over 100 m; 0 = clear air (README)
};

// The paper's values for this scenario: Table D2's (defaults of the experiments) and its
// Table 1's success rates (what a campaign's table shows beside its own).
struct PaperDefaults {
  double ule = 0.0;  // detection threshold on e_t (summed squared error on [0, 1])
  int replications_20kmh = 0;
  int replications_30kmh = 0;
  double bo_20kmh_pct = 0.0, random_20kmh_pct = 0.0, bo_30kmh_pct = 0.0, random_30kmh_pct = 0.0;
};

struct Scenario {
  std::string source;  // the file it was loaded from
  int id = 0;
  std::string name;
  char location = 'A';  // 'A'..'E' on the map
  Obstacle obstacle;
  EgoStart ego;
  double manual_trigger_distance_m = 0.0;  // centre to centre, Test 2 (30 km/h)
  Randomisation randomisation;
  double episode_s = 0.0;
  PaperDefaults paper;
};

// Parses and validates one file. Every field is checked (type, range, lo <= hi, no unknown
// fields) and so are the relations between them (the drawn start stays beyond the trigger
// distance, the drawn lateral offset stays in the lane, the episode is long enough to reach
// the obstacle). Throws cli::InputError "path: field: problem".
Scenario load_scenario(const std::string& path);

// Every scenario_*.json in `directory`, sorted by id. Throws cli::InputError for an unreadable
// directory, no such files, any bad file, or two files with the same id.
std::vector<Scenario> load_suite(const std::string& directory);

// The values of one run, each uniform within its range.
struct ScenarioDraw {
  double start_distance_m = 0.0;  // nominal + offset
  double lateral_offset_m = 0.0;  // nominal + offset
  double speed_kmh = 0.0;         // target_speed_kmh + speed_offset_kmh
  double speed_offset_kmh = 0.0;  // the drawn offset alone, for runs at another target (Test 2)
  double sun_elevation_deg = 0.0;
  double sun_azimuth_deg = 0.0;
  double brightness = 0.0;
  double haze = 0.0;
  std::uint64_t noise_seed = 0;  // for the run's camera noise, from the same stream
};

// Reproducible on every platform: one SplitMix64 stream per (seed, scenario id, replication),
// values drawn in a fixed order: start distance, lateral offset, speed, sun elevation, sun
// azimuth, brightness, haze, noise seed.
ScenarioDraw draw(const Scenario& scenario, std::uint64_t seed, std::uint32_t replication);

}  // namespace erm::sim
