#include "sim/simulator/simulator.hpp"

#include <utility>

#include "sim/world/town_map.hpp"

namespace erm::sim {

std::vector<ObstaclePrimitive> render_primitives(const std::vector<ObstacleBody>& parts) {
  std::vector<ObstaclePrimitive> out;
  out.reserve(parts.size());
  for (const ObstacleBody& p : parts) {
    ObstaclePrimitive q;
    q.shape = p.is_cylinder ? ObstaclePrimitive::Shape::cylinder : ObstaclePrimitive::Shape::box;
    q.box = p.box;
    q.cylinder = p.cylinder;
    q.rgb = p.colour_rgb;
    out.push_back(q);
  }
  return out;
}

Simulator::Simulator(Episode episode, const CameraConfig& camera, const Lighting& lighting,
                     std::uint64_t noise_seed)
    : episode_(std::move(episode)),
      renderer_(camera),
      lighting_(lighting),
      noise_seed_(noise_seed),
      obstacle_(render_primitives(episode_.obstacle_parts())) {}

StepResult Simulator::step(const hal::Action& action, Driver driver, hal::Image& frame) {
  const StepResult result = episode_.step(action, driver);
  render(frame);
  return result;
}

void Simulator::render(hal::Image& frame) noexcept {
  renderer_.render(episode_.map(), obstacle_, episode_.vehicle().pose, lighting_, noise_seed_,
                   episode_.tick(), frame);
}

}  // namespace erm::sim
