// libFuzzer target for the scenario loader (sim/scenario/scenario.hpp: load_scenario, and draw):
// scenario files are data anyone may add. Not only the JSON layer: the loader's own checks --
// every field's type and range, lo <= hi, no unknown fields, at most 32 parts, and the relations
// between fields. Whatever the file, load_scenario returns a Scenario or throws cli::InputError
// (one line, naming the file); no other exception, crash, sanitizer report or leak. A Scenario
// it returns holds what the header promises, and so does every draw from it: each value within
// its range, the drawn lateral offset inside the lane (+-1.75 m), the drawn start beyond the
// manual trigger distance, the slowest drawn speed at least 1 km/h, the run long enough to reach
// the obstacle (start / speed <= episode_s), and draw() reproducible (same seed, same values).
//
// The input: byte 0 is the draw's seed (and the replication, 0..3 from its low bits); the rest
// is the file, written to a scratch file per run (removed after it).
// Seeds (corpus_scenario/): the nine sim/scenarios files and edits of them that each check refuses.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <variant>

#include "runtime/host/cli/number_file.hpp"  // InputError
#include "sim/scenario/scenario.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

using namespace erm::sim;

bool in(double v, double lo, double hi) { return v >= lo && v <= hi; }
bool in(const Range& r, double lo, double hi) { return in(r.lo, lo, hi) && in(r.hi, lo, hi) && r.lo <= r.hi; }
bool in(double v, const Range& r) { return v >= r.lo && v <= r.hi; }

void check_scenario(const Scenario& s) {
  ERM_FUZZ_CHECK(s.id >= 1 && s.id <= 999 && !s.name.empty() && s.location >= 'A' && s.location <= 'E');
  const Obstacle& o = s.obstacle;
  ERM_FUZZ_CHECK(!o.type.empty() && o.type.find_first_not_of("abcdefghijklmnopqrstuvwxyz_") == std::string::npos);
  ERM_FUZZ_CHECK(in(o.lateral_offset_m, -1.75, 1.75) && in(o.yaw_deg, -180.0, 180.0));
  ERM_FUZZ_CHECK(!o.parts.empty() && o.parts.size() <= kMaxObstacleParts);
  for (const ObstaclePart& p : o.parts) {
    if (const auto* box = std::get_if<BoxShape>(&p.shape)) {
      ERM_FUZZ_CHECK(in(box->size_m.x, 0.01, 20.0) && in(box->size_m.y, 0.01, 20.0) && in(box->size_m.z, 0.01, 20.0));
    } else {
      const auto& c = std::get<CylinderShape>(p.shape);
      ERM_FUZZ_CHECK(in(c.radius_m, 0.005, 10.0) && in(c.height_m, 0.01, 20.0));
    }
    ERM_FUZZ_CHECK(in(p.offset_m.x, -10.0, 10.0) && in(p.offset_m.y, -10.0, 10.0) && in(p.offset_m.z, 0.0, 10.0));
  }
  ERM_FUZZ_CHECK(in(s.ego.start_distance_m, 5.0, 1000.0) && in(s.ego.target_speed_kmh, 1.0, 60.0));
  ERM_FUZZ_CHECK(in(s.manual_trigger_distance_m, 1.0, 100.0) && in(s.episode_s, 1.0, 600.0));
  const Randomisation& r = s.randomisation;
  ERM_FUZZ_CHECK(in(r.start_distance_m, -100.0, 100.0) && in(r.lateral_offset_m, -1.75, 1.75) && in(r.speed_kmh, -20.0, 20.0));
  ERM_FUZZ_CHECK(in(r.sun_elevation_deg, 0.0, 90.0) && in(r.sun_azimuth_deg, -360.0, 360.0));
  ERM_FUZZ_CHECK(r.sun_azimuth_deg.hi - r.sun_azimuth_deg.lo <= 360.0);
  ERM_FUZZ_CHECK(in(r.brightness, 0.1, 2.0) && in(r.haze, 0.0, 0.9));
  ERM_FUZZ_CHECK(in(s.paper.ule, 0.0, 12288.0) && s.paper.replications_20kmh >= 1 && s.paper.replications_20kmh <= 10000 &&
                 s.paper.replications_30kmh >= 1 && s.paper.replications_30kmh <= 10000);
  ERM_FUZZ_CHECK(in(s.paper.bo_20kmh_pct, 0.0, 100.0) && in(s.paper.random_20kmh_pct, 0.0, 100.0) &&
                 in(s.paper.bo_30kmh_pct, 0.0, 100.0) && in(s.paper.random_30kmh_pct, 0.0, 100.0));
}

void check_draw(const Scenario& s, const ScenarioDraw& d) {
  const Randomisation& r = s.randomisation;
  ERM_FUZZ_CHECK(in(d.start_distance_m - s.ego.start_distance_m, r.start_distance_m.lo - 1e-9, r.start_distance_m.hi + 1e-9));
  ERM_FUZZ_CHECK(in(d.speed_offset_kmh, r.speed_kmh) && d.speed_kmh == s.ego.target_speed_kmh + d.speed_offset_kmh);
  ERM_FUZZ_CHECK(in(d.sun_elevation_deg, r.sun_elevation_deg) && in(d.sun_azimuth_deg, r.sun_azimuth_deg));
  ERM_FUZZ_CHECK(in(d.brightness, r.brightness) && in(d.haze, r.haze));
  // The relations the loader checked, for the drawn run.
  ERM_FUZZ_CHECK(in(d.lateral_offset_m, -1.75, 1.75));
  ERM_FUZZ_CHECK(d.start_distance_m > s.manual_trigger_distance_m);
  ERM_FUZZ_CHECK(d.speed_kmh >= 1.0);
  ERM_FUZZ_CHECK(d.start_distance_m / (d.speed_kmh / 3.6) <= s.episode_s);
}

bool same(const ScenarioDraw& a, const ScenarioDraw& b) {
  const double x[] = {a.start_distance_m, a.lateral_offset_m, a.speed_kmh, a.speed_offset_kmh, a.sun_elevation_deg,
                      a.sun_azimuth_deg, a.brightness, a.haze};
  const double y[] = {b.start_distance_m, b.lateral_offset_m, b.speed_kmh, b.speed_offset_kmh, b.sun_elevation_deg,
                      b.sun_azimuth_deg, b.brightness, b.haze};
  return std::memcmp(x, y, sizeof x) == 0 && a.noise_seed == b.noise_seed;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::uint64_t seed = data[0];
  const erm::fuzz::ScratchFile file("scenario", ".json", data + 1, size - 1);
  Scenario s;
  try {
    s = load_scenario(file.path());
  } catch (const erm::cli::InputError& e) {
    const std::string what = e.what();
    if (what.find('\n') != std::string::npos) erm::fuzz::fail("an InputError that is not one line", what);
    if (what.compare(0, file.path().size(), file.path()) != 0) erm::fuzz::fail("an InputError that does not name the file", what);
    return 0;
  }
  ERM_FUZZ_CHECK(s.source == file.path());
  check_scenario(s);
  for (std::uint32_t replication = 0; replication < 4; ++replication) {
    const ScenarioDraw d = draw(s, seed, replication);
    check_draw(s, d);
    ERM_FUZZ_CHECK(same(d, draw(s, seed, replication)));
  }
  // The ends of every range, as a draw could give them (u = 0 gives lo; the clamp gives hi).
  for (const bool high : {false, true}) {
    const Randomisation& r = s.randomisation;
    ScenarioDraw d;
    d.start_distance_m = s.ego.start_distance_m + (high ? r.start_distance_m.hi : r.start_distance_m.lo);
    d.lateral_offset_m = s.obstacle.lateral_offset_m + (high ? r.lateral_offset_m.hi : r.lateral_offset_m.lo);
    d.speed_offset_kmh = r.speed_kmh.lo;  // the slowest with the farthest start: the longest run
    d.speed_kmh = s.ego.target_speed_kmh + d.speed_offset_kmh;
    d.sun_elevation_deg = r.sun_elevation_deg.lo;
    d.sun_azimuth_deg = r.sun_azimuth_deg.lo;
    d.brightness = r.brightness.lo;
    d.haze = r.haze.lo;
    check_draw(s, d);
  }
  return 0;
}
