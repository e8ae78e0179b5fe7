#include "algorithms/calibration/mle_fit.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <functional>
#include <iterator>
#include <limits>
#include <nlopt.hpp>
#include <numbers>
#include <string>
#include <utility>

#include "algorithms/calibration/burr.hpp"
#include "algorithms/calibration/distribution.hpp"
#include "algorithms/calibration/empirical.hpp"
#include "hal/base/message_text.hpp"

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

// Large samples: the whole search (grid, starts, restart: some 2,000-2,600 evaluations) runs on
// kCoarsePoints evenly spaced order statistics, whose mean log-likelihood is the sample's to a
// fraction of a percent; then each finer level (kLevelFactor times the points, the whole sample
// last) only refines the coarser level's optimum, in a few dozen evaluations (10^7 values:
// 16,384 -> 65,536 -> ... -> 4,194,304 -> 10^7 points, about 25 evaluations of the whole).
// The refinements stop on a finer change of the objective than the search: the Burr optimum lies
// in a long flat valley (loc, scale and c trade off), along which BOBYQA's steps gain little
// each, and stopping at kFTolAbs would leave it ~1e-6 nats per point short of the search's.
// Samples up to kSingleLevelMax points are searched whole, as before.
constexpr std::size_t kCoarsePoints = 1 << 14;
constexpr std::size_t kLevelFactor = 4;
constexpr std::size_t kSingleLevelMax = 4 * kCoarsePoints;
constexpr double kRefineStep = 0.05;  // log units: the coarser optimum is close
constexpr double kRefineFTolAbs = 1e-13;
// For the progress estimate: evaluations a whole search and a refinement typically take.
constexpr double kSearchEvaluations = 3000.0;
constexpr double kRefineEvaluations = 80.0;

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
      return "sample[" + std::to_string(i) + "] is not finite (got " + base::format_number(sample[i]) +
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
    return "sample has no spread: every value is " + base::format_number(sorted.front());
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
//
// One pass over the sample gives both the solved parameters and the log-likelihood at them:
// the sums the closed forms need (sum ln x', sum softplus, or the moments of ln(x - loc)) are
// the sums the log-likelihood is made of. O(n), one log and one softplus per point, no
// allocation: the objective of every evaluation of the search.
struct Profile {
  Params params;
  double loglik;
};

constexpr double kMinusInf = -std::numeric_limits<double>::infinity();

Profile profile_burr(Distribution distribution, Params p, std::span<const double> sample) {
  const double sign = distribution == Distribution::burr3 ? -1.0 : 1.0;  // softplus(-c ln x') or (c ln x')
  double sum_log_z = 0.0;
  double sum_softplus = 0.0;
  for (const double x : sample) {
    const double z = (x - p.loc) / p.scale;
    if (!(z > 0.0)) return {p, kMinusInf};  // outside the support (or NaN)
    const double log_z = std::log(z);
    sum_log_z += log_z;
    sum_softplus += softplus(sign * p.c * log_z);
  }
  const auto n = static_cast<double>(sample.size());
  p.d = std::clamp(n / sum_softplus, kBurrShapeMin, kBurrShapeMax);
  // ln pdf = ln(c d / scale) -/+ (c +/- 1) ln x' - (d + 1) softplus(...), summed.
  const double log_z_weight = distribution == Distribution::burr3 ? -(p.c + 1.0) : p.c - 1.0;
  return {p, n * std::log(p.c * p.d / p.scale) + log_z_weight * sum_log_z - (p.d + 1.0) * sum_softplus};
}

Profile profile_lognormal(Params p, std::span<const double> sample) {
  // Moments of ln(x - loc) shifted by the first point's, so the variance keeps its digits.
  const double shift = std::log(sample.front() - p.loc);
  double sum = 0.0;
  double sum_squares = 0.0;
  for (const double x : sample) {
    const double w = x - p.loc;
    if (!(w > 0.0)) return {p, kMinusInf};
    const double t = std::log(w) - shift;
    sum += t;
    sum_squares += t * t;
  }
  const auto n = static_cast<double>(sample.size());
  const double mean_shifted = sum / n;
  const double variance = std::max(0.0, sum_squares / n - mean_shifted * mean_shifted);
  const double log_scale = shift + mean_shifted;
  p.s = std::clamp(std::sqrt(variance), kLogNormalShapeMin, kLogNormalShapeMax);
  p.scale = std::exp(log_scale);
  // ln pdf = -t^2/2 - ln x' - ln(s scale) - ln(2 pi)/2 with ln x' = ln(x - loc) - ln scale:
  // sum ln x' = sum - n mean (zero but for rounding), sum t^2 = n variance / s^2.
  return {p, -0.5 * n * variance / (p.s * p.s) - (sum - n * mean_shifted) - n * std::log(p.s * p.scale) -
                 0.5 * n * std::log(2.0 * std::numbers::pi)};
}

Profile profile(Distribution distribution, const Params& p, std::span<const double> sample) {
  return distribution == Distribution::lognorm ? profile_lognormal(p, sample) : profile_burr(distribution, p, sample);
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
  // `on_evaluation` (may be empty) is called after every evaluation, for progress reports.
  Objective(Distribution distribution, std::span<const double> sample,
            const Coordinates& coordinates, std::function<void()> on_evaluation = {})
      : distribution_(distribution), sample_(sample), coordinates_(coordinates),
        on_evaluation_(std::move(on_evaluation)) {}

  Params params_at(const std::vector<double>& v) const {
    return profile(distribution_, coordinates_.decode(v), sample_).params;
  }

  // Allocates nothing once best_point_ has its size: the search's inner loop.
  double operator()(const std::vector<double>& v) {
    const double loglik = profile(distribution_, coordinates_.decode(v), sample_).loglik;
    // Finite everywhere in the box in exact arithmetic; a huge finite value keeps BOBYQA's
    // quadratic model sane should rounding ever produce -inf or NaN.
    const double value =
        std::isfinite(loglik) ? -loglik / static_cast<double>(sample_.size()) : 1e10;
    if (value < best_value_) {
      best_value_ = value;
      best_point_ = v;
    }
    ++evaluations_;
    if (on_evaluation_) on_evaluation_();
    return value;
  }

  std::size_t evaluations() const { return evaluations_; }

  static double call(const std::vector<double>& v, std::vector<double>& /*gradient*/, void* self) {
    return (*static_cast<Objective*>(self))(v);
  }

  const std::vector<double>& best_point() const { return best_point_; }

 private:
  Distribution distribution_;
  std::span<const double> sample_;
  const Coordinates& coordinates_;
  std::function<void()> on_evaluation_;
  double best_value_ = std::numeric_limits<double>::infinity();
  std::vector<double> best_point_;
  std::size_t evaluations_ = 0;
};

void search_locally(Objective& objective, const Coordinates& coordinates,
                    const std::vector<double>& start, double initial_step = kInitialStep,
                    double ftol = kFTolAbs) {
  nlopt::opt optimiser(nlopt::LN_BOBYQA, static_cast<unsigned>(start.size()));
  optimiser.set_lower_bounds(coordinates.lower());
  optimiser.set_upper_bounds(coordinates.upper());
  optimiser.set_min_objective(&Objective::call, &objective);
  optimiser.set_xtol_abs(kXTolAbs);
  optimiser.set_ftol_abs(ftol);
  optimiser.set_maxeval(kMaxEvaluationsPerStart);
  optimiser.set_initial_step(initial_step);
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

// The sizes of the levels, coarsest first, the whole sample last.
std::vector<std::size_t> level_sizes(std::size_t n) {
  if (n <= kSingleLevelMax) return {n};
  std::vector<std::size_t> sizes;
  for (std::size_t m = kCoarsePoints; 2 * m < n; m *= kLevelFactor) sizes.push_back(m);
  sizes.push_back(n);
  return sizes;
}

// m order statistics evenly spaced in rank, the smallest and the largest included (the
// smallest bounds loc, the largest carries the tail).
std::vector<double> order_statistics(std::span<const double> sorted, std::size_t m) {
  std::vector<double> out(m);
  const std::size_t last = sorted.size() - 1;
  for (std::size_t i = 0; i < m; ++i) out[i] = sorted[i * last / (m - 1)];
  return out;
}

// Reports the share of the estimated work (evaluations x points) done, over the levels.
class WorkMeter {
 public:
  WorkMeter(const std::vector<std::size_t>& sizes, const FitProgress& progress) : progress_(progress) {
    for (std::size_t k = 0; k < sizes.size(); ++k)
      total_ += static_cast<double>(sizes[k]) * (k == 0 ? kSearchEvaluations : kRefineEvaluations);
  }
  // A level of `points` begins, expected to take `evaluations`.
  void begin(std::size_t points, double evaluations) {
    done_ += stage_;
    points_ = static_cast<double>(points);
    stage_ = points_ * evaluations;
    in_stage_ = 0.0;
  }
  void evaluated() {
    if (!progress_) return;
    in_stage_ = std::min(in_stage_ + points_, 0.99 * stage_);  // a search may outrun its estimate
    progress_(std::min(1.0, (done_ + in_stage_) / total_));
  }

 private:
  const FitProgress& progress_;
  double total_ = 0.0, done_ = 0.0, stage_ = 0.0, in_stage_ = 0.0, points_ = 0.0;
};

Result<Fit> fit_parametric(Distribution distribution, std::span<const double> sorted, const FitProgress& progress) {
  const SampleSummary summary = summarise(sorted);  // of the whole sample, so every level shares the box
  const Coordinates coordinates(distribution, summary);
  const std::vector<std::size_t> sizes = level_sizes(sorted.size());
  WorkMeter meter(sizes, progress);

  // The coarsest level: rank the guesses by likelihood, refine the best few, then restart once
  // from the winner: a fresh trust region gets BOBYQA further along the flat valley of the Burr
  // loc-scale-c trade-off.
  const std::vector<double> coarse = sizes.size() > 1 ? order_statistics(sorted, sizes.front()) : std::vector<double>{};
  meter.begin(sizes.front(), kSearchEvaluations);
  Objective search(distribution, sizes.size() > 1 ? std::span<const double>(coarse) : sorted, coordinates,
                   [&] { meter.evaluated(); });
  std::vector<std::pair<double, std::vector<double>>> ranked;
  for (const Params& guess : initial_guesses(distribution, summary)) {
    std::vector<double> point = coordinates.clamp(coordinates.encode(guess));
    ranked.emplace_back(search(point), std::move(point));
  }
  std::stable_sort(ranked.begin(), ranked.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  for (std::size_t i = 0; i < std::min(kStarts, ranked.size()); ++i) {
    search_locally(search, coordinates, ranked[i].second);
  }
  search_locally(search, coordinates, search.best_point());
  std::vector<double> best = search.best_point();

  // The finer levels: each refines the optimum of the one before, from a small trust region.
  for (std::size_t k = 1; k < sizes.size(); ++k) {
    const std::vector<double> points = k + 1 < sizes.size() ? order_statistics(sorted, sizes[k]) : std::vector<double>{};
    meter.begin(sizes[k], kRefineEvaluations);
    Objective refine(distribution, k + 1 < sizes.size() ? std::span<const double>(points) : sorted, coordinates,
                     [&] { meter.evaluated(); });
    search_locally(refine, coordinates, best, kRefineStep, kRefineFTolAbs);
    best = refine.best_point();
  }
  Objective whole(distribution, sorted, coordinates);
  return scored(distribution, whole.params_at(best), sorted);
}

std::vector<double> sorted_copy(std::span<const double> sample) {
  std::vector<double> sorted(sample.begin(), sample.end());
  std::sort(sorted.begin(), sorted.end());
  return sorted;
}

Result<Fit> fit_sorted(Distribution distribution, std::span<const double> sorted, const FitProgress& progress) {
  if (std::string problem = check_fittable(distribution, sorted); !problem.empty())
    return Error{problem};
  return fit_parametric(distribution, sorted, progress);
}

}  // namespace

Result<Fit> fit(Distribution distribution, std::span<const double> sample, const FitProgress& progress) {
  if (std::string problem = check_sample(sample); !problem.empty()) return Error{problem};
  std::vector<double> sorted = sorted_copy(sample);
  if (distribution == Distribution::empirical) {
    Fit result;
    result.distribution = Distribution::empirical;
    result.n = sorted.size();
    result.sorted_sample = std::move(sorted);
    return result;
  }
  return fit_sorted(distribution, sorted, progress);
}

Result<Fit> fit_auto(std::span<const double> sample, const FitProgress& progress) {
  if (std::string problem = check_sample(sample); !problem.empty()) return Error{problem};
  const std::vector<double> sorted = sorted_copy(sample);  // once for the three families
  constexpr double kFamilies = static_cast<double>(std::size(kParametricFamilies));
  std::optional<Fit> best;
  double family = 0.0;
  for (const Distribution candidate_family : kParametricFamilies) {
    const FitProgress share = [&](double done) {
      if (progress) progress((family + done) / kFamilies);
    };
    Result<Fit> candidate = fit_sorted(candidate_family, sorted, share);
    if (!candidate) return candidate;  // auto needs every family fittable
    if (!best || *candidate->aic < *best->aic) best = *candidate;
    family += 1.0;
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
