#include "sim/world/ground_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

namespace erm::sim {
namespace {

// Slack on every bound, far above the rounding of the distances (~1e-13 m at map scale) and far
// below anything visible.
constexpr double kMargin_m = 1e-6;

}  // namespace

GroundGrid::GroundGrid(const RoadLoop& road) : origin_(road.grid_origin()) {
  const double cell_m = road.grid_cell_m() / kCellsPerRoadCell;
  inv_cell_per_m_ = 1.0 / cell_m;
  const Vec2 size = road.grid_size();
  columns_ = static_cast<std::size_t>(std::llround(size.x * inv_cell_per_m_));
  rows_ = static_cast<std::size_t>(std::llround(size.y * inv_cell_per_m_));
  codes_.assign(columns_ * rows_, kUnknown);

  const double half_diagonal_m = cell_m * std::sqrt(0.5);
  const std::span<const RoadPiece> pieces = road.pieces();
  for (std::size_t row = 0; row < rows_; ++row) {
    for (std::size_t column = 0; column < columns_; ++column) {
      const Vec2 centre = origin_ + cell_m * Vec2{static_cast<double>(column) + 0.5,
                                                  static_cast<double>(row) + 0.5};
      // The road grid's candidates hold the closest piece of every point of its cell, and this
      // cell lies inside one road cell; the others are farther everywhere in it.
      const std::span<const std::uint16_t> candidates = road.candidate_pieces(centre);
      if (candidates.empty()) continue;
      double best_m = std::numeric_limits<double>::infinity(), second_m = best_m;
      std::size_t best_piece = candidates[0];
      for (const std::uint16_t i : candidates) {
        const double d = std::sqrt(pieces[i].distance_squared(centre));
        if (d < best_m) {
          second_m = best_m;
          best_m = d;
          best_piece = i;
        } else {
          second_m = std::min(second_m, d);
        }
      }
      // Across the cell every distance moves by at most the half-diagonal.
      const double lo_m = best_m - half_diagonal_m - kMargin_m;
      const double hi_m = best_m + half_diagonal_m + kMargin_m;
      std::uint8_t& code = codes_[row * columns_ + column];
      if (const std::optional<GroundKind> kind = uniform_ground_kind(lo_m, hi_m)) {
        code = static_cast<std::uint8_t>(*kind);
      } else if (second_m - half_diagonal_m - kMargin_m > hi_m &&
                 best_piece < static_cast<std::size_t>(kUnknown - kFirstPiece)) {
        code = static_cast<std::uint8_t>(kFirstPiece + best_piece);
      }
    }
  }
}

GroundKind GroundGrid::kind_on_centre_line(const RoadLoop& road, std::size_t piece,
                                           Vec2 point) noexcept {
  const RoadFrame frame = road.locate_on(piece, point);
  return ground_kind(frame.s_m, frame.lateral_m);
}

double GroundGrid::uniform_fraction() const noexcept {
  const auto n = std::count_if(codes_.begin(), codes_.end(),
                               [](std::uint8_t c) { return c < kFirstPiece; });
  return static_cast<double>(n) / static_cast<double>(std::max<std::size_t>(codes_.size(), 1));
}

double GroundGrid::single_piece_fraction() const noexcept {
  const auto n = std::count_if(codes_.begin(), codes_.end(), [](std::uint8_t c) {
    return c >= kFirstPiece && c != kUnknown;
  });
  return static_cast<double>(n) / static_cast<double>(std::max<std::size_t>(codes_.size(), 1));
}

}  // namespace erm::sim
