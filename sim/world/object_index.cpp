#include "sim/world/object_index.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace erm::sim {
namespace {

struct Bounds {
  Vec2 lo, hi;
};

Bounds bounds_of(const OrientedBox2& box) noexcept {
  Bounds b{box.centre, box.centre};
  for (const Vec2 c : box.corners()) {
    b.lo = {std::min(b.lo.x, c.x), std::min(b.lo.y, c.y)};
    b.hi = {std::max(b.hi.x, c.x), std::max(b.hi.y, c.y)};
  }
  return b;
}

Bounds bounds_of(Vec2 centre, double radius_m) noexcept {
  return {centre - Vec2{radius_m, radius_m}, centre + Vec2{radius_m, radius_m}};
}

// Every object's bounds, in the order buildings, poles, trees.
template <class F>
void for_each_object(const Furniture& furniture, F&& f) {
  for (std::size_t i = 0; i < furniture.buildings.size(); ++i) {
    f(ObjectRef{ObjectKind::building, static_cast<std::uint32_t>(i)},
      bounds_of(furniture.buildings[i].box.footprint));
  }
  for (std::size_t i = 0; i < furniture.poles.size(); ++i) {
    const Cylinder3& c = furniture.poles[i].cylinder;
    f(ObjectRef{ObjectKind::pole, static_cast<std::uint32_t>(i)}, bounds_of(c.centre, c.radius_m));
  }
  for (std::size_t i = 0; i < furniture.trees.size(); ++i) {
    const Circle2 c = furniture.trees[i].footprint();
    f(ObjectRef{ObjectKind::tree, static_cast<std::uint32_t>(i)}, bounds_of(c.centre, c.radius_m));
  }
}

}  // namespace

ObjectIndex::ObjectIndex(const Furniture& furniture) {
  Bounds all{{std::numeric_limits<double>::max(), std::numeric_limits<double>::max()},
             {std::numeric_limits<double>::lowest(), std::numeric_limits<double>::lowest()}};
  for_each_object(furniture, [&](ObjectRef, const Bounds& b) {
    all.lo = {std::min(all.lo.x, b.lo.x), std::min(all.lo.y, b.lo.y)};
    all.hi = {std::max(all.hi.x, b.hi.x), std::max(all.hi.y, b.hi.y)};
  });
  if (all.lo.x > all.hi.x) all = {{0.0, 0.0}, {0.0, 0.0}};  // no objects: one empty cell
  origin_ = all.lo;
  columns_ = static_cast<std::size_t>(std::floor((all.hi.x - all.lo.x) / cell_m_)) + 1;
  rows_ = static_cast<std::size_t>(std::floor((all.hi.y - all.lo.y) / cell_m_)) + 1;

  // Two passes, counting then filling, give the flat cell lists.
  std::vector<std::uint32_t> counts(columns_ * rows_ + 1, 0);
  const auto visit = [&](const Bounds& b, auto&& per_cell) {
    std::size_t c0 = 0, r0 = 0, c1 = 0, r1 = 0;
    cell_range(b.lo, b.hi, c0, r0, c1, r1);
    for (std::size_t r = r0; r <= r1; ++r) {
      for (std::size_t c = c0; c <= c1; ++c) per_cell(r * columns_ + c);
    }
  };
  for_each_object(furniture, [&](ObjectRef, const Bounds& b) {
    visit(b, [&](std::size_t cell) { ++counts[cell + 1]; });
  });
  for (std::size_t i = 1; i < counts.size(); ++i) counts[i] += counts[i - 1];
  offsets_ = counts;
  refs_.resize(offsets_.back());
  for_each_object(furniture, [&](ObjectRef ref, const Bounds& b) {
    visit(b, [&](std::size_t cell) { refs_[counts[cell]++] = ref; });
  });
}

bool ObjectIndex::cell_range(Vec2 lo, Vec2 hi, std::size_t& c0, std::size_t& r0, std::size_t& c1,
                             std::size_t& r1) const noexcept {
  const auto clamp_index = [](double v, std::size_t n) {
    return static_cast<std::size_t>(std::clamp(v, 0.0, static_cast<double>(n - 1)));
  };
  const double x0 = std::floor((lo.x - origin_.x) / cell_m_);
  const double x1 = std::floor((hi.x - origin_.x) / cell_m_);
  const double y0 = std::floor((lo.y - origin_.y) / cell_m_);
  const double y1 = std::floor((hi.y - origin_.y) / cell_m_);
  const double last_column = static_cast<double>(columns_ - 1);
  const double last_row = static_cast<double>(rows_ - 1);
  // NaN compares false everywhere, so it counts as outside too.
  if (!(x1 >= 0.0 && y1 >= 0.0 && x0 <= last_column && y0 <= last_row)) return false;
  c0 = clamp_index(x0, columns_);
  c1 = clamp_index(x1, columns_);
  r0 = clamp_index(y0, rows_);
  r1 = clamp_index(y1, rows_);
  return true;
}

std::size_t ObjectIndex::objects_near(const OrientedBox2& footprint, double margin_m,
                                      std::span<ObjectRef> out) const noexcept {
  Bounds query = bounds_of(footprint);
  query.lo -= Vec2{margin_m, margin_m};
  query.hi += Vec2{margin_m, margin_m};
  std::size_t c0 = 0, r0 = 0, c1 = 0, r1 = 0;
  if (!cell_range(query.lo, query.hi, c0, r0, c1, r1)) return 0;
  std::size_t found = 0;
  for (std::size_t r = r0; r <= r1; ++r) {
    for (std::size_t c = c0; c <= c1; ++c) {
      const std::size_t cell = r * columns_ + c;
      for (std::uint32_t k = offsets_[cell]; k < offsets_[cell + 1]; ++k) {
        const ObjectRef ref = refs_[k];
        // An object spanning several cells was listed in each: keep its first sighting. Only
        // the written prefix can be checked, so past a full `out` the count may repeat some.
        const auto written = out.first(std::min(found, out.size()));
        if (std::find(written.begin(), written.end(), ref) != written.end()) continue;
        if (found < out.size()) out[found] = ref;
        ++found;
      }
    }
  }
  return found;
}

}  // namespace erm::sim
