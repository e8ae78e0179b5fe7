#pragma once
// Distributions fitted to nominal reconstruction errors by maximum likelihood, and the choice
// among them by AIC. Host-side: allocates, never throws for bad input.

#include <cstddef>
#include <functional>
#include <optional>
#include <span>
#include <vector>

#include "algorithms/calibration/params.hpp"
#include "algorithms/calibration/result.hpp"

namespace erm::calibration {

struct Fit {
  Distribution distribution = Distribution::empirical;
  Params params;                      // the fields parameter_names() lists; the others NaN
  std::optional<double> loglik;       // absent for empirical
  std::optional<double> aic;          // 2k - 2 loglik, k = number of parameters; absent for empirical
  std::size_t n = 0;                  // sample size
  std::vector<double> sorted_sample;  // empirical only: that model is the data itself
};

// Called now and then during a fit with the share of its work done, in [0, 1]: for a progress
// bar on large samples (a fit of 10^7 values takes tens of seconds).
using FitProgress = std::function<void(double done)>;

// Maximum-likelihood fit of one family (or the empirical distribution) to `sample`.
// The sample must be non-empty and finite; a parametric fit also needs more points than
// parameters and at least two distinct values. Deterministic: same sample, same fit.
// The search keeps Burr c and d in [0.05, 200], the log-normal s in [0.001, 20], and loc below
// min(sample) by at least 1e-6 (median - min); a result on such a bound says the family suits the
// sample badly (e.g. a density infinite at loc), not that the search failed.
// Each evaluation of the search is one pass over the sample without allocation; a sample of
// more than 65,536 points is searched on 16,384 of its order statistics and the optimum refined
// on finer ones and then the whole sample (mle_fit.cpp), so 10^7 values fit in under a minute.
Result<Fit> fit(Distribution distribution, std::span<const double> sample, const FitProgress& progress = {});

// Fits every parametric family (burr3, burr12, lognorm) and returns the one with the lowest AIC;
// on a tie the earlier in that order.
Result<Fit> fit_auto(std::span<const double> sample, const FitProgress& progress = {});

// Given parameters scored on `sample`: loglik and aic (loglik = -inf, aic = +inf when a point lies
// outside the support). For empirical, the same as fit(). Errors name the bad parameter or point.
Result<Fit> evaluate(Distribution distribution, const Params& params,
                     std::span<const double> sample);

}  // namespace erm::calibration
