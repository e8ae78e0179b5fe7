#pragma once
// Maximises the acquisition over the action box [0, 1]^2: deterministic, allocation-free and
// bounded in time.
//   1. scan: a fixed grid of G x G candidates (corners and edges included), evaluated in one
//      batch (vectorised in the GP);
//   2. refine: from the best R candidates, projected quasi-Newton (BFGS on the free
//      coordinates, active bounds fixed; projected backtracking line search) with analytic
//      gradients, at most I iterations each;
//   3. the best refined point wins; ties go to the better-ranked start, and scan ties to the
//      lower grid index, so the same state always gives the same action.

#include <array>
#include <cstddef>

#include "algorithms/bo/acquisition.hpp"
#include "hal/base/status.hpp"

namespace erm::bo {

struct MaximiserConfig {
  std::size_t grid_points_per_axis = 13;  // G: spacing 1/12 ~ 0.083, a quarter length-scale
  std::size_t refine_starts = 3;          // R
  std::size_t max_iterations = 30;        // I, per start
};

struct AcquisitionMaximum {
  ActionPoint at{0.5, 0.5};
  double value = 0.0;
  std::size_t evaluations = 0;  // gradient evaluations in the refinement (for benchmarks)
};

// invalid_argument unless 2 <= G <= 32, 1 <= R <= min(8, G^2), I <= 100.
base::Status validate(const MaximiserConfig& config) noexcept;

class AcquisitionMaximiser {
 public:
  static constexpr std::size_t kMaxGridPointsPerAxis = 32;
  static constexpr std::size_t kMaxStarts = 8;
  static constexpr std::size_t kMaxIterations = 100;
  static constexpr std::size_t kMaxLineSearchHalvings = 20;

  AcquisitionMaximiser() noexcept;

  // invalid_argument (nothing changed) unless validate(config) is ok.
  base::Status configure(const MaximiserConfig& config) noexcept;
  const MaximiserConfig& config() const noexcept { return config_; }

  AcquisitionMaximum maximise(UcbAcquisition& acquisition) noexcept;

 private:
  AcquisitionMaximum refine(const UcbAcquisition& acquisition, ActionPoint start) const noexcept;

  static constexpr std::size_t kMaxCandidates = kMaxGridPointsPerAxis * kMaxGridPointsPerAxis;
  MaximiserConfig config_{};
  std::size_t candidate_count_ = 0;
  std::array<ActionPoint, kMaxCandidates> candidates_{};
  std::array<double, kMaxCandidates> values_{};
};

}  // namespace erm::bo
