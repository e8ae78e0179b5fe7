#include "algorithms/calibration/threshold.hpp"

#include <string>

#include "algorithms/calibration/distribution.hpp"
#include "algorithms/calibration/empirical.hpp"
#include "hal/base/message_text.hpp"

namespace erm::calibration {

namespace {

// rho = 0 or 1 would put ULe at the edge of the support (for these families, loc or +inf).
std::string check_rho(double rho) {
  if (rho > 0.0 && rho < 1.0) return "";
  return "rho must be in (0, 1) (got " + base::format_number(rho) + ")";
}

}  // namespace

Result<double> quantile(const Fit& fit, double rho) {
  if (fit.distribution != Distribution::empirical) {
    return quantile(fit.distribution, fit.params, rho);
  }
  if (std::string problem = check_rho(rho); !problem.empty()) return Error{problem};
  if (fit.sorted_sample.empty()) return Error{"the empirical distribution has no sample"};
  return empirical_quantile(fit.sorted_sample, rho);
}

Result<double> quantile(Distribution distribution, const Params& params, double rho) {
  if (distribution == Distribution::empirical) {
    return Error{"empirical quantiles need the sample: use fit(Distribution::empirical, sample)"};
  }
  if (std::string problem = check_rho(rho); !problem.empty()) return Error{problem};
  if (std::string problem = validate(distribution, params); !problem.empty()) return Error{problem};
  return ppf(distribution, params, rho);
}

}  // namespace erm::calibration
