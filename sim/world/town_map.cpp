#include "sim/world/town_map.hpp"

#include "sim/world/town_layout.hpp"

namespace erm::sim {

TownMap::TownMap()
    : road_(town_layout::loop_pieces()),
      ground_grid_(road_),
      furniture_(place_furniture(road_, town_layout::kFurnitureSeed)),
      index_(furniture_),
      locations_(make_locations(road_, town_layout::kLocations)) {}

std::optional<Location> TownMap::location(char id) const noexcept {
  for (const Location& l : locations_) {
    if (l.id == id) return l;
  }
  return std::nullopt;
}

}  // namespace erm::sim
