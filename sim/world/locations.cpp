#include "sim/world/locations.hpp"

namespace erm::sim {

std::array<Location, 5> make_locations(const RoadLoop& road,
                                       std::span<const town_layout::LocationSpec, 5> specs) {
  std::array<Location, 5> locations{};
  for (std::size_t i = 0; i < specs.size(); ++i) {
    const town_layout::LocationSpec& spec = specs[i];
    const RoadPiece& piece = road.pieces()[spec.piece];
    const double s_m = road.wrap_s(piece.start_s_m + spec.into_piece_m);
    locations[i] = {spec.id, s_m, road.lane_pose(s_m, Lane::forward), piece.is_arc,
                    piece.curvature_per_m};
  }
  return locations;
}

}  // namespace erm::sim
