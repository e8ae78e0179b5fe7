#include "sim/scenario/scenario.hpp"

#include <algorithm>

#include "hal/base/split_mix.hpp"

namespace erm::sim {
namespace {

// Each key is folded in through a full SplitMix64 output, so neighbouring seeds, ids and
// replications start unrelated streams.
std::uint64_t stream_seed(std::uint64_t seed, int id, std::uint32_t replication) {
  std::uint64_t h = base::SplitMix64(seed).next();
  h = base::SplitMix64(h ^ static_cast<std::uint64_t>(id)).next();
  return base::SplitMix64(h ^ replication).next();
}

// Uniform on [lo, hi]; the clamp keeps rounding of lo + (hi - lo) * u from passing hi.
double uniform_in(base::SplitMix64& rng, Range r) { return std::min(r.hi, r.lo + (r.hi - r.lo) * rng.uniform()); }

}  // namespace

ScenarioDraw draw(const Scenario& scenario, std::uint64_t seed, std::uint32_t replication) {
  base::SplitMix64 rng(stream_seed(seed, scenario.id, replication));
  const Randomisation& r = scenario.randomisation;
  ScenarioDraw d;
  d.start_distance_m = scenario.ego.start_distance_m + uniform_in(rng, r.start_distance_m);
  d.lateral_offset_m = scenario.obstacle.lateral_offset_m + uniform_in(rng, r.lateral_offset_m);
  d.speed_offset_kmh = uniform_in(rng, r.speed_kmh);
  d.speed_kmh = scenario.ego.target_speed_kmh + d.speed_offset_kmh;
  d.sun_elevation_deg = uniform_in(rng, r.sun_elevation_deg);
  d.sun_azimuth_deg = uniform_in(rng, r.sun_azimuth_deg);
  d.brightness = uniform_in(rng, r.brightness);
  d.haze = uniform_in(rng, r.haze);
  d.noise_seed = rng.next();
  return d;
}

}  // namespace erm::sim
