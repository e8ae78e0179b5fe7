#include "sim/episode/lane_distance.hpp"

#include <algorithm>

namespace erm::sim {

namespace {
double lane_scale(const RoadPiece& piece, double lateral_m) noexcept {
  return 1.0 - piece.curvature_per_m * lateral_m;
}
}  // namespace

double lane_length_between(const RoadLoop& road, double s_from_m, double s_to_m,
                           double lateral_m) noexcept {
  const auto pieces = road.pieces();
  const double from_m = road.wrap_s(s_from_m);
  double span_m = road.wrap_s(s_to_m) - from_m;
  if (span_m < 0.0) span_m += road.length_m();
  std::size_t index = road.piece_index_at(from_m);
  double into_piece_m = from_m - pieces[index].start_s_m;
  double length_m = 0.0;
  while (span_m > 0.0) {
    const RoadPiece& piece = pieces[index];
    const double take_m = std::clamp(piece.length_m - into_piece_m, 0.0, span_m);
    length_m += take_m * lane_scale(piece, lateral_m);
    span_m -= take_m;
    into_piece_m = 0.0;
    index = (index + 1) % pieces.size();
  }
  return length_m;
}

double s_behind(const RoadLoop& road, double s_to_m, double distance_m, double lateral_m) noexcept {
  const auto pieces = road.pieces();
  const double to_m = road.wrap_s(s_to_m);
  std::size_t index = road.piece_index_at(to_m);
  double into_piece_m = to_m - pieces[index].start_s_m;
  double remaining_m = distance_m;
  for (;;) {
    const RoadPiece& piece = pieces[index];
    const double scale = lane_scale(piece, lateral_m);
    if (into_piece_m * scale >= remaining_m) {
      return road.wrap_s(piece.start_s_m + into_piece_m - remaining_m / scale);
    }
    remaining_m -= into_piece_m * scale;
    index = (index + pieces.size() - 1) % pieces.size();
    into_piece_m = pieces[index].length_m;
  }
}

}  // namespace erm::sim
