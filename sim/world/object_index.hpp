#pragma once
// A uniform grid over the static objects, so a collision or clearance check looks at the few
// objects near the car rather than all of them. Each object is listed in every cell its
// bounding box touches; a query returns each object once.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "sim/geometry/oriented_box.hpp"
#include "sim/geometry/vec.hpp"
#include "sim/world/furniture.hpp"

namespace erm::sim {

enum class ObjectKind : std::uint8_t { building,
                                       pole,
                                       tree };

struct ObjectRef {
  ObjectKind kind = ObjectKind::building;
  std::uint32_t index = 0;  // into Furniture::buildings, poles or trees
};
constexpr bool operator==(ObjectRef a, ObjectRef b) noexcept {
  return a.kind == b.kind && a.index == b.index;
}

class ObjectIndex {
 public:
  explicit ObjectIndex(const Furniture& furniture);

  // Writes the objects whose bounding boxes share a grid cell with the query's bounding box
  // (a superset of those within `margin_m` of it) into `out`, each once, and returns how many
  // it wrote. A result above out.size() means `out` was too small: only out.size() were
  // written and the result is then an upper bound on the number near.
  std::size_t objects_near(const OrientedBox2& footprint, double margin_m,
                           std::span<ObjectRef> out) const noexcept;

 private:
  void insert(ObjectRef ref, Vec2 lo, Vec2 hi);
  bool cell_range(Vec2 lo, Vec2 hi, std::size_t& c0, std::size_t& r0, std::size_t& c1,
                  std::size_t& r1) const noexcept;

  Vec2 origin_;
  double cell_m_ = 8.0;
  std::size_t columns_ = 0;
  std::size_t rows_ = 0;
  // Cell c lists refs_[offsets_[c] .. offsets_[c + 1]).
  std::vector<std::uint32_t> offsets_;
  std::vector<ObjectRef> refs_;
};

}  // namespace erm::sim
