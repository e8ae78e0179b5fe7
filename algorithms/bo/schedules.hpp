#pragma once
// The two time-dependent terms of the response (METHOD.md section 5), as parameterised
// families with the paper's values as defaults. A custom function may replace either.
//
//   age penalty  q(tau) = 6.15 ln(tau) + 0.1, added to a stored rate of age tau = i - j >= 1:
//                older evidence looks worse, so the responder keeps re-checking its choice;
//   exploration  beta(t) = max(beta_k, beta_0 - 0.0028 t^2), t = i - 1 the 0-based step index:
//                0.07 at the first step, 0 (pure exploitation) from t = 5 on.

#include <cstddef>

#include "hal/base/status.hpp"

namespace erm::bo {

struct AgePenalty {
  double log_gain = 6.15;
  double offset = 0.1;
  double (*custom)(std::size_t tau) noexcept = nullptr;  // replaces the formula when set

  double operator()(std::size_t tau) const noexcept;
};

struct ExplorationSchedule {
  double beta_0 = 0.07;
  double curvature = 0.0028;
  double beta_k = 0.0;  // the floor the paper's constraint beta(t >= t_k) = beta_k sets
  double (*custom)(std::size_t t) noexcept = nullptr;

  double operator()(std::size_t t) const noexcept;
};

// invalid_argument for non-finite parameters, or a schedule that can go negative (beta_k < 0).
base::Status validate(const AgePenalty& penalty) noexcept;
base::Status validate(const ExplorationSchedule& schedule) noexcept;

}  // namespace erm::bo
