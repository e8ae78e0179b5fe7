#pragma once
// ULe, the detection threshold: the rho one-sided limit of the nominal error distribution,
// P(e < ULe) = rho. The paper fits a Burr III and takes rho = 0.995 (ULe = 35.65).

#include "algorithms/calibration/mle_fit.hpp"
#include "algorithms/calibration/params.hpp"
#include "algorithms/calibration/result.hpp"

namespace erm::calibration {

// ULe of a fitted (or evaluated) distribution, the empirical one included. rho in (0, 1).
Result<double> quantile(const Fit& fit, double rho);

// ULe of a parametric family with given parameters, no sample needed. rho in (0, 1).
Result<double> quantile(Distribution distribution, const Params& params, double rho);

}  // namespace erm::calibration
