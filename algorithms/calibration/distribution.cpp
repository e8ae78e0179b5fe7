#include "algorithms/calibration/distribution.hpp"

#include <limits>

#include "algorithms/calibration/burr.hpp"
#include "algorithms/calibration/lognormal.hpp"

namespace erm::calibration {

namespace {

// Calls `use(family)` with the concrete family `distribution` names.
template <class Use>
double with_family(Distribution distribution, const Params& p, Use use) {
  switch (distribution) {
    case Distribution::burr3: return use(Burr3{p.c, p.d, p.loc, p.scale});
    case Distribution::burr12: return use(Burr12{p.c, p.d, p.loc, p.scale});
    case Distribution::lognorm: return use(LogNormal{p.s, p.loc, p.scale});
    case Distribution::empirical: break;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

double logpdf(Distribution distribution, const Params& params, double x) {
  return with_family(distribution, params, [x](const auto& family) { return family.logpdf(x); });
}

double cdf(Distribution distribution, const Params& params, double x) {
  return with_family(distribution, params, [x](const auto& family) { return family.cdf(x); });
}

double ppf(Distribution distribution, const Params& params, double q) {
  return with_family(distribution, params, [q](const auto& family) { return family.ppf(q); });
}

double sample_from_uniform(Distribution distribution, const Params& params, double uniform) {
  return ppf(distribution, params, uniform);
}

double log_likelihood(Distribution distribution, const Params& params,
                      std::span<const double> sample) {
  return with_family(distribution, params, [sample](const auto& family) {
    double sum = 0.0;
    for (const double x : sample) sum += family.logpdf(x);
    return sum;
  });
}

}  // namespace erm::calibration
