#pragma once
// A fine lookup table over the road grid's area that answers ground_at without locating the
// point on the road for most points: the renderer asks for the ground under every ground ray,
// and neighbouring rays land in the same few square metres.
//
// Each 0.5 m cell (ten per cell of the road grid, aligned with it) holds one of
// - a ground kind, when the whole cell lies inside one band of the cross-section (the distance
//   to the centreline changes by at most the half-diagonal across a cell, since it is
//   1-Lipschitz; the dashed centre line is never cached, its kind depends on s);
// - the road piece that is the closest one everywhere in the cell, by a margin, when a band edge
//   crosses it: the point is then projected onto that piece alone;
// - nothing: the full RoadLoop::locate.
// The answers are exactly those of ground_at(road, point), bit for bit (the first two are
// proven conservatively at construction; tests compare the two over the map), so the renderer's
// frames do not change. ~1.3 MB, built in a few tens of milliseconds.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "sim/geometry/vec.hpp"
#include "sim/world/cross_section.hpp"
#include "sim/world/ground.hpp"
#include "sim/world/road_loop.hpp"

namespace erm::sim {

class GroundGrid {
 public:
  // The road must be the one later passed to ground_at.
  explicit GroundGrid(const RoadLoop& road);

  GroundSample ground_at(const RoadLoop& road, Vec2 point) const noexcept {
    return ground_sample(kind_at(road, point));
  }
  // ground_at(road, point).kind. Inline for the cells of one band (most of them): the renderer
  // asks for every ground ray.
  GroundKind kind_at(const RoadLoop& road, Vec2 point) const noexcept {
    const double column = (point.x - origin_.x) * inv_cell_per_m_;
    const double row = (point.y - origin_.y) * inv_cell_per_m_;
    if (!(column >= 0.0 && row >= 0.0 && column < static_cast<double>(columns_) &&
          row < static_cast<double>(rows_))) {
      return sim::ground_at(road, point).kind;  // also catches NaN
    }
    // Non-negative from here: the conversions truncate, which is floor.
    const std::uint8_t code =
        codes_[static_cast<std::size_t>(row) * columns_ + static_cast<std::size_t>(column)];
    return code < kFirstPiece ? static_cast<GroundKind>(code)
                              : kind_in_mixed_cell(road, code, point);
  }

  // Share of cells answered without any projection, and with one piece's: for tests and notes.
  double uniform_fraction() const noexcept;
  double single_piece_fraction() const noexcept;

  static constexpr double kCellsPerRoadCell = 10.0;

 private:
  // Codes below kFirstPiece are GroundKind values; kFirstPiece + i is piece i; kUnknown is
  // neither.
  static constexpr std::uint8_t kFirstPiece = 0x40;
  static constexpr std::uint8_t kUnknown = 0xFF;

  static GroundKind kind_in_mixed_cell(const RoadLoop& road, std::uint8_t code,
                                       Vec2 point) noexcept {
    if (code == kUnknown) return sim::ground_at(road, point).kind;
    // The closest piece is known. Off the centre line the band depends on the distance alone
    // (ground_kind ignores s there), which needs no atan2 in a curve.
    const std::size_t piece = code - kFirstPiece;
    const double distance_m = road.pieces()[piece].distance_fast(point);
    if (distance_m > cross_section::kCentreLineHalfWidth_m) return ground_kind(0.0, distance_m);
    return kind_on_centre_line(road, piece, point);
  }
  static GroundKind kind_on_centre_line(const RoadLoop& road, std::size_t piece,
                                        Vec2 point) noexcept;

  Vec2 origin_;
  double inv_cell_per_m_ = 2.0;
  std::size_t columns_ = 0;
  std::size_t rows_ = 0;
  std::vector<std::uint8_t> codes_;  // row-major
};

}  // namespace erm::sim
