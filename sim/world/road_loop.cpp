#include "sim/world/road_loop.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace erm::sim {
namespace {

// How far beyond the loop's bounding box the grid reaches: ground rays hitting farther away
// are rare (the horizon), and fall back to trying every piece.
constexpr double kGridMargin_m = 80.0;
// Spacing of the centreline samples used to bound piece-to-cell distances when the grid is built.
constexpr double kGridSampleSpacing_m = 1.0;

struct Box2 {
  Vec2 lo, hi;
};

// Plain square roots rather than std::hypot (no overflow to guard against at map scale):
// glibc's hypot was most of the map's construction time.
double distance_to_box(Vec2 p, const Box2& box) noexcept {
  const double dx = std::max({box.lo.x - p.x, 0.0, p.x - box.hi.x});
  const double dy = std::max({box.lo.y - p.y, 0.0, p.y - box.hi.y});
  return std::sqrt(dx * dx + dy * dy);
}

double farthest_corner_distance(Vec2 p, const Box2& box) noexcept {
  const double dx = std::max(std::abs(p.x - box.lo.x), std::abs(p.x - box.hi.x));
  const double dy = std::max(std::abs(p.y - box.lo.y), std::abs(p.y - box.hi.y));
  return std::sqrt(dx * dx + dy * dy);
}

}  // namespace

Vec2 RoadPiece::point_at(double local_s_m) const noexcept {
  return is_arc ? arc.point_at(local_s_m) : segment.point_at(local_s_m);
}

double RoadPiece::heading_at(double local_s_m) const noexcept {
  return is_arc ? arc.heading_at(local_s_m) : segment.heading_at(local_s_m);
}

PieceProjection RoadPiece::project(Vec2 point) const noexcept {
  return is_arc ? sim::project(arc, point) : sim::project(segment, point);
}

double RoadPiece::distance_squared(Vec2 point) const noexcept {
  if (!is_arc) {
    const Vec2 v = point - segment.start;
    const double u = std::clamp(dot(v, direction), 0.0, length_m);
    return norm_squared(v - u * direction);
  }
  const Vec2 offset = point - arc.centre;
  if (in_wedge(offset)) {
    const double radial = std::sqrt(norm_squared(offset)) - arc.radius_m;
    return radial * radial;
  }
  return std::min(norm_squared(offset - arc.radius_m * start_radial),
                  norm_squared(offset - arc.radius_m * end_radial));
}

PieceProjection RoadPiece::project_fast(Vec2 point) const noexcept {
  if (!is_arc) {
    const Vec2 v = point - segment.start;
    const double u = std::clamp(dot(v, direction), 0.0, length_m);
    const Vec2 closest = segment.start + u * direction;
    return {u, cross(direction, v), std::sqrt(norm_squared(point - closest)), closest};
  }
  const Vec2 offset = point - arc.centre;
  const double r = std::sqrt(norm_squared(offset));
  const double lateral = sign * (arc.radius_m - r);
  if (in_wedge(offset)) {
    double travelled = std::atan2(sign * cross(start_radial, offset), dot(start_radial, offset));
    if (travelled < 0.0) travelled += 2.0 * std::numbers::pi;
    const double s = std::min(arc.radius_m * travelled, length_m);
    const Vec2 closest = r > 0.0 ? arc.centre + (arc.radius_m / r) * offset : point_at(s);
    return {s, lateral, std::abs(r - arc.radius_m), closest};
  }
  // Beyond the swept angle the closest point is an end; ties go to the start, as in project().
  const Vec2 first = arc.centre + arc.radius_m * start_radial;
  const Vec2 last = arc.centre + arc.radius_m * end_radial;
  const double to_first = std::sqrt(norm_squared(point - first));
  const double to_last = std::sqrt(norm_squared(point - last));
  if (to_first <= to_last) return {0.0, lateral, to_first, first};
  return {length_m, lateral, to_last, last};
}

RoadLoop::RoadLoop(std::span<const PieceSpec> pieces, Pose2 start) {
  Vec2 position = start.position();
  double yaw_rad = start.yaw_rad;
  double s_m = 0.0;
  pieces_.reserve(pieces.size());
  for (const PieceSpec& spec : pieces) {
    RoadPiece piece;
    piece.start_s_m = s_m;
    if (spec.is_curve()) {
      const double sign = spec.sweep_rad >= 0.0 ? 1.0 : -1.0;
      piece.is_arc = true;
      // The centre lies on the side the curve turns to; the start is a radius away from it.
      piece.arc = {position + sign * spec.radius_m * perp(unit_at(yaw_rad)), spec.radius_m,
                   yaw_rad - sign * 0.5 * std::numbers::pi, spec.sweep_rad};
      piece.length_m = piece.arc.length_m();
      piece.curvature_per_m = sign / spec.radius_m;
      piece.sign = sign;
      piece.start_radial = unit_at(piece.arc.start_angle_rad);
      piece.end_radial = unit_at(piece.arc.start_angle_rad + spec.sweep_rad);
      piece.sweep_abs_rad = std::abs(spec.sweep_rad);
      position = piece.arc.point_at(piece.length_m);
      yaw_rad += spec.sweep_rad;
    } else {
      piece.segment = {position, position + spec.length_m * unit_at(yaw_rad)};
      piece.length_m = spec.length_m;
      piece.direction = unit_at(yaw_rad);
      position = piece.segment.end;
    }
    s_m += piece.length_m;
    pieces_.push_back(piece);
  }
  length_m_ = s_m;
  closure_gap_m_ = norm(position - start.position());
  build_grid();
}

double RoadLoop::wrap_s(double s_m) const noexcept {
  double s = std::fmod(s_m, length_m_);
  if (s < 0.0) s += length_m_;
  return s >= length_m_ ? 0.0 : s;  // fmod of a tiny negative can round up to L
}

std::size_t RoadLoop::piece_index_at(double s_m) const noexcept {
  const double s = wrap_s(s_m);
  // The last piece whose start is at or before s.
  const auto after = std::upper_bound(pieces_.begin(), pieces_.end(), s,
                                      [](double v, const RoadPiece& p) { return v < p.start_s_m; });
  return static_cast<std::size_t>(after - pieces_.begin()) - 1;
}

Pose2 RoadLoop::pose_at(double s_m) const noexcept {
  const double s = wrap_s(s_m);
  const RoadPiece& piece = pieces_[piece_index_at(s)];
  const double local = std::min(s - piece.start_s_m, piece.length_m);
  const Vec2 p = piece.point_at(local);
  return {p.x, p.y, wrap_angle(piece.heading_at(local))};
}

Pose2 RoadLoop::lane_pose(double s_m, Lane lane) const noexcept {
  constexpr double kLaneCentre_m = 1.75;
  const Pose2 centre = pose_at(s_m);
  const bool forward = lane == Lane::forward;
  const Vec2 p = centre.to_world({0.0, forward ? -kLaneCentre_m : kLaneCentre_m});
  return {p.x, p.y, forward ? centre.yaw_rad : wrap_angle(centre.yaw_rad + std::numbers::pi)};
}

double RoadLoop::curvature_at(double s_m) const noexcept {
  return pieces_[piece_index_at(s_m)].curvature_per_m;
}

Vec2 RoadLoop::offset_point(double s_m, double lateral_m) const noexcept {
  return pose_at(s_m).to_world({0.0, lateral_m});
}

RoadFrame RoadLoop::frame_from(std::size_t piece,
                               const PieceProjection& projection) const noexcept {
  // The distance carries the side's sign: when the closest point is an end of the piece (only
  // far from the road, well inside a curve) the offset from the extended line would understate it.
  return {wrap_s(pieces_[piece].start_s_m + projection.s_m),
          std::copysign(projection.distance_m, projection.lateral_m), projection.distance_m, piece};
}

RoadFrame RoadLoop::locate_brute_force(Vec2 point) const noexcept {
  std::size_t best = 0;
  PieceProjection best_projection = pieces_[0].project(point);
  for (std::size_t i = 1; i < pieces_.size(); ++i) {
    const PieceProjection projection = pieces_[i].project(point);
    if (projection.distance_m < best_projection.distance_m) {
      best = i;
      best_projection = projection;
    }
  }
  return frame_from(best, best_projection);
}

bool RoadLoop::grid_cell(Vec2 point, std::size_t& cell) const noexcept {
  const double column = std::floor((point.x - grid_origin_.x) / grid_cell_m_);
  const double row = std::floor((point.y - grid_origin_.y) / grid_cell_m_);
  if (!(column >= 0.0 && row >= 0.0 && column < static_cast<double>(grid_columns_) &&
        row < static_cast<double>(grid_rows_))) {
    return false;  // also catches NaN
  }
  cell = static_cast<std::size_t>(row) * grid_columns_ + static_cast<std::size_t>(column);
  return true;
}

std::span<const std::uint16_t> RoadLoop::candidate_pieces(Vec2 point) const noexcept {
  std::size_t cell = 0;
  if (!grid_cell(point, cell)) return {};
  return std::span<const std::uint16_t>(grid_pieces_)
      .subspan(grid_offsets_[cell], grid_offsets_[cell + 1] - grid_offsets_[cell]);
}

RoadFrame RoadLoop::locate(Vec2 point) const noexcept {
  std::size_t cell = 0;
  if (!grid_cell(point, cell)) return locate_brute_force(point);
  // Candidates are in increasing piece order and ties keep the first, as in the brute force.
  const std::uint32_t first = grid_offsets_[cell], last = grid_offsets_[cell + 1];
  std::size_t best = grid_pieces_[first];
  double best_squared = pieces_[best].distance_squared(point);
  for (std::uint32_t k = first + 1; k < last; ++k) {
    const double squared = pieces_[grid_pieces_[k]].distance_squared(point);
    if (squared < best_squared) {
      best = grid_pieces_[k];
      best_squared = squared;
    }
  }
  return frame_from(best, pieces_[best].project_fast(point));
}

RoadFrame RoadLoop::locate_on(std::size_t piece, Vec2 point) const noexcept {
  return frame_from(piece, pieces_[piece].project_fast(point));
}

void RoadLoop::build_grid() {
  // Dense centreline samples per piece; every point of a piece lies within half a spacing of
  // one of them, which turns sample distances into safe bounds.
  struct Sampled {
    std::vector<Vec2> points;
    double half_spacing_m = 0.0;
  };
  std::vector<Sampled> sampled(pieces_.size());
  Box2 bounds{{std::numeric_limits<double>::max(), std::numeric_limits<double>::max()},
              {std::numeric_limits<double>::lowest(), std::numeric_limits<double>::lowest()}};
  for (std::size_t i = 0; i < pieces_.size(); ++i) {
    const RoadPiece& piece = pieces_[i];
    const auto intervals =
        static_cast<std::size_t>(std::ceil(piece.length_m / kGridSampleSpacing_m)) + 1;
    const double spacing = piece.length_m / static_cast<double>(intervals);
    sampled[i].half_spacing_m = 0.5 * spacing;
    for (std::size_t k = 0; k <= intervals; ++k) {
      const Vec2 p = piece.point_at(spacing * static_cast<double>(k));
      sampled[i].points.push_back(p);
      bounds.lo = {std::min(bounds.lo.x, p.x), std::min(bounds.lo.y, p.y)};
      bounds.hi = {std::max(bounds.hi.x, p.x), std::max(bounds.hi.y, p.y)};
    }
  }
  grid_origin_ = bounds.lo - Vec2{kGridMargin_m, kGridMargin_m};
  const Vec2 extent = bounds.hi - bounds.lo + Vec2{2.0 * kGridMargin_m, 2.0 * kGridMargin_m};
  grid_columns_ = static_cast<std::size_t>(std::ceil(extent.x / grid_cell_m_));
  grid_rows_ = static_cast<std::size_t>(std::ceil(extent.y / grid_cell_m_));

  std::vector<double> lower(pieces_.size()), upper(pieces_.size());
  grid_offsets_.assign(1, 0);
  for (std::size_t row = 0; row < grid_rows_; ++row) {
    for (std::size_t column = 0; column < grid_columns_; ++column) {
      const Vec2 lo = grid_origin_ + grid_cell_m_ * Vec2{static_cast<double>(column),
                                                         static_cast<double>(row)};
      const Box2 cell{lo, lo + Vec2{grid_cell_m_, grid_cell_m_}};
      // lower: no point of the cell is closer to the piece; upper: every point of the cell is
      // at least this close to it. A piece farther than the best upper bound can never win.
      double best_upper = std::numeric_limits<double>::max();
      for (std::size_t i = 0; i < pieces_.size(); ++i) {
        lower[i] = upper[i] = std::numeric_limits<double>::max();
        for (const Vec2 p : sampled[i].points) {
          lower[i] = std::min(lower[i], distance_to_box(p, cell));
          upper[i] = std::min(upper[i], farthest_corner_distance(p, cell));
        }
        lower[i] -= sampled[i].half_spacing_m;
        best_upper = std::min(best_upper, upper[i]);
      }
      for (std::size_t i = 0; i < pieces_.size(); ++i) {
        if (lower[i] <= best_upper) grid_pieces_.push_back(static_cast<std::uint16_t>(i));
      }
      grid_offsets_.push_back(static_cast<std::uint32_t>(grid_pieces_.size()));
    }
  }
}

}  // namespace erm::sim
