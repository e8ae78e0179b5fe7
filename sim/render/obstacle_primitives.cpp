#include "sim/render/obstacle_primitives.hpp"

#include <variant>

namespace erm::sim {

std::size_t obstacle_primitives(const Obstacle& obstacle, const Pose2& pose,
                                std::span<ObstaclePrimitive> out) noexcept {
  std::size_t n = 0;
  for (const ObstaclePart& part : obstacle.parts) {
    if (n == out.size()) break;
    ObstaclePrimitive& p = out[n++];
    const Vec2 base = pose.to_world({part.offset_m.x, part.offset_m.y});
    p.rgb = {part.colour.r, part.colour.g, part.colour.b};
    if (const auto* box = std::get_if<BoxShape>(&part.shape)) {
      p.shape = ObstaclePrimitive::Shape::box;
      p.box = {{base, 0.5 * box->size_m.x, 0.5 * box->size_m.y, pose.yaw_rad},
               part.offset_m.z,
               part.offset_m.z + box->size_m.z};
    } else {
      const auto& cyl = std::get<CylinderShape>(part.shape);
      p.shape = ObstaclePrimitive::Shape::cylinder;
      p.cylinder = {base, cyl.radius_m, part.offset_m.z, part.offset_m.z + cyl.height_m};
    }
  }
  return n;
}

}  // namespace erm::sim
