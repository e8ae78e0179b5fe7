#pragma once
// The parametric families behind one Distribution tag, so that fitting and thresholding are
// written once for all of them.
//
// Unchecked on purpose: these are the inner loops of the fits. Preconditions for every function:
// `distribution` is parametric (not empirical; otherwise the result is NaN) and
// validate(distribution, params) is "". The checked entry points are in mle_fit.hpp and
// threshold.hpp.

#include <span>

#include "algorithms/calibration/params.hpp"

namespace erm::calibration {

double logpdf(Distribution distribution, const Params& params, double x);
double cdf(Distribution distribution, const Params& params, double x);
double ppf(Distribution distribution, const Params& params, double q);

// Inverse-CDF sampling: maps a uniform draw in (0, 1) to a draw of the distribution.
double sample_from_uniform(Distribution distribution, const Params& params, double uniform);

// Sum of logpdf over the sample; -inf if any point lies outside the support.
double log_likelihood(Distribution distribution, const Params& params,
                      std::span<const double> sample);

}  // namespace erm::calibration
