#pragma once
// Maximises the acquisition over the action box [0, 1]^2: deterministic, allocation-free and
// bounded in time.
//   1. scan: a fixed grid of G x G candidates (corners and edges included). A response adds
//      one GP point per step and never moves one, so the kernel values k(candidate, x_j) are
//      cached per point: each step computes one new column, and with beta = 0 the scan is
//      then the product of that cache with the GP's weights. With beta > 0 (the first five
//      steps, few points) the GP's batch posterior is used;
//   2. refine: the best candidates in rank order, skipping any within 0.6 grid spacings of
//      where an earlier refinement ended, until R have been refined; each by projected Newton
//      (exact Hessian where UCB has one: beta = 0 and a twice-differentiable kernel; BFGS
//      otherwise), active bounds fixed, steps capped at 0.1, projected backtracking line
//      search, at most I iterations;
//   3. the best refined point wins; ties go to the better-ranked start, and scan ties to the
//      lower grid index, so the same state always gives the same action.

#include <array>
#include <cstddef>

#include "algorithms/bo/acquisition.hpp"
#include "hal/base/status.hpp"

namespace erm::bo {

// Defaults from the reference check (erm-bench bo, closed-loop states at length-scale 0.1):
// G = 13 with R = 3 missed the global maximum in 4 of 1,160 steps; G = 16 with R = 4 or 5 in
// 1 of 5,800; G = 16 with R = 6 in none of 5,800.
struct MaximiserConfig {
  std::size_t grid_points_per_axis = 16;  // G: spacing 1/15 ~ 0.067, two thirds of a length-scale
  std::size_t refine_starts = 6;          // R
  std::size_t max_iterations = 30;        // I, per start
};

struct AcquisitionMaximum {
  ActionPoint at{0.5, 0.5};
  double value = 0.0;
  std::size_t evaluations = 0;  // gradient evaluations in the refinement (for benchmarks)
};

// invalid_argument unless 2 <= G <= 24, 1 <= R <= min(8, G^2), I <= 100.
base::Status validate(const MaximiserConfig& config) noexcept;

class AcquisitionMaximiser {
 public:
  static constexpr std::size_t kMaxGridPointsPerAxis = 24;
  static constexpr std::size_t kMaxStarts = 8;
  static constexpr std::size_t kMaxRanked = 24;  // best candidates considered as starts
  static constexpr std::size_t kMaxIterations = 100;
  static constexpr std::size_t kMaxLineSearchHalvings = 20;

  AcquisitionMaximiser() noexcept;

  // invalid_argument (nothing changed) unless validate(config) is ok.
  base::Status configure(const MaximiserConfig& config) noexcept;
  const MaximiserConfig& config() const noexcept { return config_; }

  AcquisitionMaximum maximise(UcbAcquisition& acquisition) noexcept;

 private:
  AcquisitionMaximum refine(const UcbAcquisition& acquisition, ActionPoint start) const noexcept;
  void scan(UcbAcquisition& acquisition) noexcept;
  void update_kernel_cache(const ResponseGp& gp) noexcept;

  static constexpr std::size_t kMaxCandidates = kMaxGridPointsPerAxis * kMaxGridPointsPerAxis;
  MaximiserConfig config_{};
  std::size_t candidate_count_ = 0;
  std::array<ActionPoint, kMaxCandidates> candidates_{};
  std::array<double, kMaxCandidates> values_{};

  // kernel_cache_[j * kMaxCandidates + c] = k(candidate c, x_j) for the first cached_count_
  // points, valid while the GP's points and kernel are those cached.
  std::array<double, kMaxResponseSteps * kMaxCandidates> kernel_cache_{};
  std::array<ActionPoint, kMaxResponseSteps> cached_points_{};
  std::size_t cached_count_ = 0;
  gp::KernelParameters<2> cached_kernel_{};
};

}  // namespace erm::bo
