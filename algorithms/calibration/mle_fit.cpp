#include "algorithms/calibration/mle_fit.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <nlopt.hpp>
#include <string>
#include <utility>

#include "algorithms/calibration/burr.hpp"
#include "algorithms/calibration/distribution.hpp"
#include "algorithms/calibration/empirical.hpp"
#include "algorithms/calibration/format.hpp"

namespace erm::calibration {

namespace {

// The search box. Every point of it is a valid distribution with the whole sample in its support.
// Shapes: Burr c and d outside [0.05, 200] describe nothing an error distribution looks like; the
// log-normal s gets a lower floor because a near-symmetric sample drives s -> 0 as loc -> -inf.
constexpr double kBurrShapeMin = 0.05;
constexpr double kBurrShapeMax = 200.0;
constexpr double kLogNormalShapeMin = 1e-3;
constexpr double kLogNormalShapeMax = 20.0;
// loc = min(sample) - gap, gap in width * [1e-6, 1e4]: strictly below the smallest error, and away
// from it because for c d < 1 (Burr) the likelihood grows without bound as loc -> min(sample).
constexpr double kGapMin = 1e-6;
constexpr double kGapMax = 1e4;
// scale in width * [1e-12, 1e12]: wide enough for any shape in the box, finite for the optimiser.
constexpr double kScaleMin = 1e-12;
constexpr double kScaleMax = 1e12;

// Local search: BOBYQA (quadratic models, bounded, derivative-free) in log coordinates.
constexpr double kInitialStep = 0.3;  // in log units: +-35 % on every positive quantity
constexpr double kXTolAbs = 1e-7;     // log units, i.e. relative 1e-7 on c, gap, scale
constexpr double kFTolAbs = 1e-11;    // on the mean negative log-likelihood per point
constexpr int kMaxEvaluationsPerStart = 2000;
constexpr std::size_t kStarts = 3;  // best grid points refined locally

struct SampleSummary {
  double min;
  double median;
  // The unit of the search box: median - min, robust where the range is not (a Burr tail can put
  // the maximum a thousand widths out); the range when half the sample sits on its minimum.
  double width;
};

SampleSummary summarise(std::span<const double> sorted) {
  const double median = empirical_quantile(sorted, 0.5);
  const double width =
      median > sorted.front() ? median - sorted.front() : sorted.back() - sorted.front();
  return {sorted.front(), median, width};
}

std::size_t parameter_count(Distribution distribution) {
  return parameter_names(distribution).size();
}

double mean(std::span<const double> values, auto transform) {
  double sum = 0.0;
  for (const double x : values) sum += transform(x);
  return sum / static_cast<double>(values.size());
}

// A parametric distribution with its log-likelihood and AIC on `sample`.
Fit scored(Distribution distribution, const Params& params, std::span<const double> sample) {
  Fit result;
  result.distribution = distribution;
  result.params = params;
  result.n = sample.size();
  result.loglik = log_likelihood(distribution, params, sample);
  result.aic = 2.0 * static_cast<double>(parameter_count(distribution)) - 2.0 * *result.loglik;
  return result;
}

std::string check_sample(std::span<const double> sample) {
  if (sample.empty()) return "sample is empty";
  for (std::size_t i = 0; i < sample.size(); ++i) {
    if (!std::isfinite(sample[i])) {
      return "sample[" + std::to_string(i) + "] is not finite (got " + format_number(sample[i]) +
             ")";
    }
  }
  return "";
}

std::string check_fittable(Distribution distribution, std::span<const double> sorted) {
  const std::size_t k = parameter_count(distribution);
  if (sorted.size() <= k) {
    return "a " + std::string(to_string(distribution)) + " fit needs more than " +
           std::to_string(k) + " points (got " + std::to_string(sorted.size()) + ")";
  }
  if (sorted.front() == sorted.back()) {
    return "sample has no spread: every value is " + format_number(sorted.front());
  }
  return "";
}

// Maximum likelihood in closed form for the parameters that allow it once the others are fixed,
// which takes them out of the numerical search (fewer dimensions, and the strongly correlated
// Burr c-d pair becomes a function of c):
//  - Burr: ln F (III) and ln(1 - F) (XII) are d times a function of x, so the score equation
//    n/d + sum ln G_1(x_i) = 0 gives d = -n / sum ln G_1(x_i), G_1 being that function at d = 1.
//  - log-normal: ln(x - loc) is normal, so ln scale is its mean and s its standard deviation.
// Clamping into the box keeps the constrained maximum: the profile is concave in d, unimodal in s.
Params solve_closed_form(Distribution distribution, Params p, std::span<const double> sample) {
  if (distribution == Distribution::burr3) {
    const Burr3 unit_d{p.c, 1.0, p.loc, p.scale};
    p.d = std::clamp(-1.0 / mean(sample, [&](double x) { return unit_d.logcdf(x); }), kBurrShapeMin,
                     kBurrShapeMax);
  } else if (distribution == Distribution::burr12) {
    const Burr12 unit_d{p.c, 1.0, p.loc, p.scale};
    p.d = std::clamp(-1.0 / mean(sample, [&](double x) { return unit_d.logsf(x); }), kBurrShapeMin,
                     kBurrShapeMax);
  } else {
    const double log_scale = mean(sample, [&](double x) { return std::log(x - p.loc); });
    const double variance = mean(sample, [&](double x) {
      const double deviation = std::log(x - p.loc) - log_scale;
      return deviation * deviation;
    });
    p.s = std::clamp(std::sqrt(variance), kLogNormalShapeMin, kLogNormalShapeMax);
    p.scale = std::exp(log_scale);
  }
  return p;
}

// The optimiser's coordinates: logarithms, so that the box is scale-free, of what is left once
// solve_closed_form() has taken its share. Burr: [ln c, ln gap, ln scale]; log-normal: [ln gap].
class Coordinates {
 public:
  Coordinates(Distribution distribution, const SampleSummary& summary)
      : distribution_(distribution), summary_(summary) {}

  std::vector<double> encode(const Params& p) const {
    const double log_gap = std::log(summary_.min - p.loc);
    if (distribution_ == Distribution::lognorm) return {log_gap};
    return {std::log(p.c), log_gap, std::log(p.scale)};
  }

  // The coordinates' share of the parameters; the rest are NaN until solve_closed_form().
  Params decode(const std::vector<double>& v) const {
    Params p;
    if (distribution_ == Distribution::lognorm) {
      p.loc = summary_.min - std::exp(v[0]);
    } else {
      p.c = std::exp(v[0]);
      p.loc = summary_.min - std::exp(v[1]);
      p.scale = std::exp(v[2]);
    }
    return p;
  }

  std::vector<double> lower() const { return corner(kBurrShapeMin, kGapMin, kScaleMin); }
  std::vector<double> upper() const { return corner(kBurrShapeMax, kGapMax, kScaleMax); }

  // Moves a point strictly inside the box; BOBYQA needs its start there.
  std::vector<double> clamp(std::vector<double> v) const {
    const std::vector<double> lo = lower();
    const std::vector<double> hi = upper();
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = std::clamp(v[i], lo[i] + 1e-6, hi[i] - 1e-6);
    return v;
  }

 private:
  // A corner of the box; gap and scale in units of the sample's width.
  std::vector<double> corner(double c, double gap, double scale) const {
    Params p;
    p.c = c;
    p.loc = summary_.min - gap * summary_.width;
    p.scale = scale * summary_.width;
    return encode(p);
  }

  Distribution distribution_;
  SampleSummary summary_;
};

// Mean negative log-likelihood per point as a function of the coordinates. Remembers the best
// point it has seen, so a local search that ends in an NLopt error still yields its progress.
class Objective {
 public:
  Objective(Distribution distribution, std::span<const double> sample,
            const Coordinates& coordinates)
      : distribution_(distribution), sample_(sample), coordinates_(coordinates) {}

  Params params_at(const std::vector<double>& v) const {
    return solve_closed_form(distribution_, coordinates_.decode(v), sample_);
  }

  double operator()(const std::vector<double>& v) {
    const double loglik = log_likelihood(distribution_, params_at(v), sample_);
    // Finite everywhere in the box in exact arithmetic; a huge finite value keeps BOBYQA's
    // quadratic model sane should rounding ever produce -inf or NaN.
    const double value =
        std::isfinite(loglik) ? -loglik / static_cast<double>(sample_.size()) : 1e10;
    if (value < best_value_) {
      best_value_ = value;
      best_point_ = v;
    }
    return value;
  }

  static double call(const std::vector<double>& v, std::vector<double>& /*gradient*/, void* self) {
    return (*static_cast<Objective*>(self))(v);
  }

  const std::vector<double>& best_point() const { return best_point_; }

 private:
  Distribution distribution_;
  std::span<const double> sample_;
  const Coordinates& coordinates_;
  double best_value_ = std::numeric_limits<double>::infinity();
  std::vector<double> best_point_;
};

void search_locally(Objective& objective, const Coordinates& coordinates,
                    const std::vector<double>& start) {
  nlopt::opt optimiser(nlopt::LN_BOBYQA, static_cast<unsigned>(start.size()));
  optimiser.set_lower_bounds(coordinates.lower());
  optimiser.set_upper_bounds(coordinates.upper());
  optimiser.set_min_objective(&Objective::call, &objective);
  optimiser.set_xtol_abs(kXTolAbs);
  optimiser.set_ftol_abs(kFTolAbs);
  optimiser.set_maxeval(kMaxEvaluationsPerStart);
  optimiser.set_initial_step(kInitialStep);
  std::vector<double> point = coordinates.clamp(start);
  double value = 0.0;
  try {
    optimiser.optimize(point, value);
  } catch (const std::exception&) {
    // Round-off limits and the like: the objective has kept the best point evaluated so far.
  }
}

// Starting points spread over the plausible region: a grid of gaps below the smallest error and,
// for Burr, of c, each with the scales that put the median where the sample's is for a few d.
std::vector<Params> initial_guesses(Distribution distribution, const SampleSummary& summary) {
  constexpr double kGaps[] = {1e-4, 1e-3, 1e-2, 0.1, 0.3, 1.0, 3.0, 10.0, 100.0};  // x width
  std::vector<Params> guesses;
  for (const double gap : kGaps) {
    Params p;
    p.loc = summary.min - gap * summary.width;
    if (distribution == Distribution::lognorm) {
      guesses.push_back(p);
      continue;
    }
    for (const double c : {1.0, 3.0, 10.0, 30.0}) {
      for (const double d : {0.3, 1.0, 3.0}) {
        Params standard;
        standard.c = c;
        standard.d = d;
        standard.loc = 0.0;
        standard.scale = 1.0;
        p.c = c;
        p.scale = (summary.median - p.loc) / ppf(distribution, standard, 0.5);
        guesses.push_back(p);
      }
    }
  }
  return guesses;
}

Result<Fit> fit_parametric(Distribution distribution, std::span<const double> sorted) {
  const SampleSummary summary = summarise(sorted);
  const Coordinates coordinates(distribution, summary);
  Objective objective(distribution, sorted, coordinates);

  // Rank the guesses by likelihood, refine the best few, then restart once from the winner:
  // a fresh trust region gets BOBYQA further along the flat valley of the Burr loc-scale-c
  // trade-off.
  std::vector<std::pair<double, std::vector<double>>> ranked;
  for (const Params& guess : initial_guesses(distribution, summary)) {
    std::vector<double> point = coordinates.clamp(coordinates.encode(guess));
    ranked.emplace_back(objective(point), std::move(point));
  }
  std::stable_sort(ranked.begin(), ranked.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  for (std::size_t i = 0; i < std::min(kStarts, ranked.size()); ++i) {
    search_locally(objective, coordinates, ranked[i].second);
  }
  search_locally(objective, coordinates, objective.best_point());

  return scored(distribution, objective.params_at(objective.best_point()), sorted);
}

std::vector<double> sorted_copy(std::span<const double> sample) {
  std::vector<double> sorted(sample.begin(), sample.end());
  std::sort(sorted.begin(), sorted.end());
  return sorted;
}

}  // namespace

Result<Fit> fit(Distribution distribution, std::span<const double> sample) {
  if (std::string problem = check_sample(sample); !problem.empty()) return Error{problem};
  std::vector<double> sorted = sorted_copy(sample);
  if (distribution == Distribution::empirical) {
    Fit result;
    result.distribution = Distribution::empirical;
    result.n = sorted.size();
    result.sorted_sample = std::move(sorted);
    return result;
  }
  if (std::string problem = check_fittable(distribution, sorted); !problem.empty())
    return Error{problem};
  return fit_parametric(distribution, sorted);
}

Result<Fit> fit_auto(std::span<const double> sample) {
  std::optional<Fit> best;
  for (const Distribution family : kParametricFamilies) {
    Result<Fit> candidate = fit(family, sample);
    if (!candidate) return candidate;  // auto needs every family fittable
    if (!best || *candidate->aic < *best->aic) best = *candidate;
  }
  return *best;
}

Result<Fit> evaluate(Distribution distribution, const Params& params,
                     std::span<const double> sample) {
  if (distribution == Distribution::empirical) return fit(distribution, sample);
  if (std::string problem = validate(distribution, params); !problem.empty()) return Error{problem};
  if (std::string problem = check_sample(sample); !problem.empty()) return Error{problem};
  Params own;  // only this family's fields
  for (const std::string_view name : parameter_names(distribution)) {
    set_parameter(own, name, *get_parameter(params, name));
  }
  return scored(distribution, own, sample);
}

}  // namespace erm::calibration
