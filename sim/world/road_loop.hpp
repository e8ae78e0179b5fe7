#pragma once
// A closed two-way road: its centreline as a chain of straight segments and circular arcs,
// parametrised by arc length s in [0, L). Lanes drive on the right: relative to the direction
// of increasing s, the forward lane's centre lies 1.75 m to the right (lateral -1.75 m, left is
// positive) and the backward lane, travelled towards decreasing s, 1.75 m to the left.
//
// locate() is what the renderer calls for every ground ray, so it looks the candidate pieces up
// in a uniform grid built once at construction instead of projecting onto every piece.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <span>
#include <vector>

#include "sim/geometry/pose.hpp"
#include "sim/geometry/road_piece.hpp"
#include "sim/geometry/vec.hpp"
#include "sim/world/road_piece_spec.hpp"

namespace erm::sim {

enum class Lane { forward,
                  backward };

struct RoadPiece {
  bool is_arc = false;
  Segment2 segment;  // when !is_arc
  Arc2 arc;          // when is_arc
  double start_s_m = 0.0;
  double length_m = 0.0;
  double curvature_per_m = 0.0;  // 1/R, left positive; 0 on straights

  Vec2 point_at(double local_s_m) const noexcept;
  double heading_at(double local_s_m) const noexcept;
  // The geometry module's projection: the reference the fast path below is tested against.
  PieceProjection project(Vec2 point) const noexcept;

  // The fast path of RoadLoop::locate: the squared distance to the piece without any
  // trigonometry (candidates compete on it), then the full projection for the winner only.
  double distance_squared(Vec2 point) const noexcept;
  PieceProjection project_fast(Vec2 point) const noexcept;
  // project_fast(point).distance_m, the same bits, without the arc length (no atan2): all the
  // ground bands but the dashed centre line need. Inline: the ground grid's per-ray path.
  double distance_fast(Vec2 point) const noexcept;
  // Whether a direction from an arc's centre lies within its swept wedge.
  bool in_wedge(Vec2 offset_from_centre) const noexcept;

  // Precomputed for the fast path.
  Vec2 direction;     // segment: unit vector from start to end
  double sign = 1.0;  // arc: +1 counter-clockwise, -1 clockwise
  Vec2 start_radial;  // arc: unit vectors from the centre to the ends
  Vec2 end_radial;
  double sweep_abs_rad = 0.0;
};

inline bool RoadPiece::in_wedge(Vec2 offset) const noexcept {
  const bool after_start = sign * cross(start_radial, offset) >= 0.0;
  const bool before_end = sign * cross(offset, end_radial) >= 0.0;
  return sweep_abs_rad <= std::numbers::pi ? (after_start && before_end)
                                           : (after_start || before_end);
}

inline double RoadPiece::distance_fast(Vec2 point) const noexcept {
  // Each expression as in project_fast, so that the result is bit-identical.
  if (!is_arc) {
    const Vec2 v = point - segment.start;
    const double u = std::clamp(dot(v, direction), 0.0, length_m);
    const Vec2 closest = segment.start + u * direction;
    return std::sqrt(norm_squared(point - closest));
  }
  const Vec2 offset = point - arc.centre;
  if (in_wedge(offset)) return std::abs(std::sqrt(norm_squared(offset)) - arc.radius_m);
  const Vec2 first = arc.centre + arc.radius_m * start_radial;
  const Vec2 last = arc.centre + arc.radius_m * end_radial;
  const double to_first = std::sqrt(norm_squared(point - first));
  const double to_last = std::sqrt(norm_squared(point - last));
  return to_first <= to_last ? to_first : to_last;
}

// The centreline point closest to a query point.
struct RoadFrame {
  double s_m = 0.0;         // in [0, L)
  double lateral_m = 0.0;   // distance_m signed by side: left of +s positive
  double distance_m = 0.0;  // Euclidean distance to that closest point
  std::size_t piece = 0;    // index into pieces()
};

class RoadLoop {
 public:
  // Chains the pieces from `start`. The caller makes them close (town_layout solves for it);
  // closure_gap_m() reports how well they did.
  explicit RoadLoop(std::span<const PieceSpec> pieces, Pose2 start = {});

  double length_m() const noexcept { return length_m_; }
  std::span<const RoadPiece> pieces() const noexcept { return pieces_; }
  // Distance between the end of the last piece and the start of the first.
  double closure_gap_m() const noexcept { return closure_gap_m_; }

  // Any s, wrapped into [0, L).
  double wrap_s(double s_m) const noexcept;
  std::size_t piece_index_at(double s_m) const noexcept;
  // The centreline point and the heading of travel towards increasing s.
  Pose2 pose_at(double s_m) const noexcept;
  // A lane centre and its direction of travel: the backward lane faces towards decreasing s.
  Pose2 lane_pose(double s_m, Lane lane) const noexcept;
  // 1/R, left positive relative to +s; 0 on straights.
  double curvature_at(double s_m) const noexcept;
  // The point at lateral offset `lateral_m` (left positive) beside the centreline at s.
  Vec2 offset_point(double s_m, double lateral_m) const noexcept;

  // The closest centreline point, through the grid (outside it, every piece is tried).
  RoadFrame locate(Vec2 point) const noexcept;
  // The same answer by the geometry module's projection onto every piece: the reference for
  // tests, and the answer outside the grid.
  RoadFrame locate_brute_force(Vec2 point) const noexcept;
  // locate's answer when `piece` is known to be the closest (the ground grid knows it for most
  // points): the same projection, without comparing candidates.
  RoadFrame locate_on(std::size_t piece, Vec2 point) const noexcept;

  // The grid's candidate pieces for a point (every piece that can be closest anywhere in its
  // cell, in increasing index order); empty outside the grid. For lookup tables built on top.
  std::span<const std::uint16_t> candidate_pieces(Vec2 point) const noexcept;
  // The grid's extent: [grid_origin(), grid_origin() + grid_size()), cells of grid_cell_m().
  Vec2 grid_origin() const noexcept { return grid_origin_; }
  Vec2 grid_size() const noexcept {
    return grid_cell_m_ * Vec2{static_cast<double>(grid_columns_), static_cast<double>(grid_rows_)};
  }
  double grid_cell_m() const noexcept { return grid_cell_m_; }

 private:
  RoadFrame frame_from(std::size_t piece, const PieceProjection& projection) const noexcept;
  // The cell of a point, or false outside the grid (and for NaN).
  bool grid_cell(Vec2 point, std::size_t& cell) const noexcept;
  void build_grid();

  std::vector<RoadPiece> pieces_;
  double length_m_ = 0.0;
  double closure_gap_m_ = 0.0;

  // Uniform grid over the loop's bounding box plus a margin; cell c lists the pieces
  // grid_pieces_[grid_offsets_[c] .. grid_offsets_[c + 1]), in increasing index order.
  Vec2 grid_origin_;
  double grid_cell_m_ = 5.0;
  std::size_t grid_columns_ = 0;
  std::size_t grid_rows_ = 0;
  std::vector<std::uint32_t> grid_offsets_;
  std::vector<std::uint16_t> grid_pieces_;
};

}  // namespace erm::sim
