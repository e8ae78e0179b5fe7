#pragma once
// The nominal town: the road loop, its street furniture with a spatial index, the ground grid,
// and locations A-E. Built once (~0.2 s in a release build, mostly the two lookup grids); every
// query is noexcept and allocation-free, so the simulator's tick path may use it.

#include <array>
#include <optional>
#include <span>

#include "sim/world/furniture.hpp"
#include "sim/world/ground.hpp"
#include "sim/world/ground_grid.hpp"
#include "sim/world/locations.hpp"
#include "sim/world/object_index.hpp"
#include "sim/world/road_loop.hpp"

namespace erm::sim {

class TownMap {
 public:
  TownMap();  // the one nominal town of town_layout

  const RoadLoop& road() const noexcept { return road_; }
  // sim::ground_at(road(), point), through the ground grid (the renderer's per-ray query).
  GroundSample ground_at(Vec2 point) const noexcept { return ground_grid_.ground_at(road_, point); }
  GroundKind ground_kind_at(Vec2 point) const noexcept {
    return ground_grid_.kind_at(road_, point);
  }
  const GroundGrid& ground_grid() const noexcept { return ground_grid_; }

  std::span<const Building> buildings() const noexcept { return furniture_.buildings; }
  std::span<const Pole> poles() const noexcept { return furniture_.poles; }
  std::span<const Tree> trees() const noexcept { return furniture_.trees; }
  const Furniture& furniture() const noexcept { return furniture_; }
  // Candidates for a collision or clearance check; see ObjectIndex::objects_near.
  std::size_t objects_near(const OrientedBox2& footprint, double margin_m,
                           std::span<ObjectRef> out) const noexcept {
    return index_.objects_near(footprint, margin_m, out);
  }

  // 'A'..'E'; nothing for any other id (scenario files name locations by letter).
  std::optional<Location> location(char id) const noexcept;
  std::span<const Location> locations() const noexcept { return locations_; }

 private:
  RoadLoop road_;
  GroundGrid ground_grid_;
  Furniture furniture_;
  ObjectIndex index_;
  std::array<Location, 5> locations_;
};

}  // namespace erm::sim
