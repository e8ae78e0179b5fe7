#pragma once
// One world-frame primitive of an obstacle as the renderer draws it.

#include <array>
#include <cstdint>

#include "sim/geometry/ray.hpp"

namespace erm::sim {

struct ObstaclePrimitive {
  enum class Shape : std::uint8_t { box,
                                    cylinder };
  Shape shape = Shape::box;
  Box3 box;            // when shape == box
  Cylinder3 cylinder;  // when shape == cylinder
  std::array<std::uint8_t, 3> rgb{};
};

}  // namespace erm::sim
