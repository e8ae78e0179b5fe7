#include "sim/experiment/detector_study.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "algorithms/calibration/block_maxima.hpp"

namespace erm::sim {
namespace {

using executive::DetectorSignal;

// A ULe no statistic reaches, for collecting a drive's peak statistic (finite: the detector
// requires it; small enough that margin + ULe keeps the statistic to ~1e-7).
constexpr double kPeakCollectionUle = 1e9;

detection::DetectorConfig extrapolate(std::size_t median) {
  detection::DetectorConfig c;
  c.median_window = median;
  return c;
}

detection::DetectorConfig persistence(std::size_t k, std::size_t n, std::size_t median) {
  detection::DetectorConfig c;
  c.rule = detection::DetectionRule::persistence;
  c.persistence_count = k;
  c.persistence_window = n;
  c.median_window = median;
  return c;
}

ReplaySetup setup_for(const DetectorCandidate& c, double ule, const std::map<char, detection::NominalBaseline>* baselines,
                      const executive::ArmingConfig& arming) {
  ReplaySetup s;
  s.rule = c.rule;
  s.rule.ule = ule;
  s.signal = c.signal;
  s.arming = arming;
  s.baselines = c.baseline ? baselines : nullptr;
  return s;
}

double median_of(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

// Poisson P(X <= k; lambda), summed in log space (k is a few thousand at most).
double poisson_cdf(int k, double lambda) {
  if (lambda <= 0.0) return 1.0;
  double term = -lambda, sum = std::exp(term);
  for (int i = 1; i <= k; ++i) {
    term += std::log(lambda) - std::log(static_cast<double>(i));
    sum += std::exp(term);
  }
  return std::min(1.0, sum);
}

// The lambda at which f(lambda) crosses `target`, f decreasing in lambda.
template <class F>
double solve_decreasing(F f, double target, double hi) {
  double lo = 0.0;
  while (f(hi) > target) hi *= 2.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (f(mid) > target ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

void count_first_trigger(FirstTriggers& t, const DriveSeries& drive, const ReplayResult& r) {
  ++t.drives;
  if (r.fires.empty()) {
    ++t.never;
    return;
  }
  const double gap = drive.ticks[r.fires.front()].bumper_gap_m;
  if (gap >= 20.0) ++t.far;
  else if (gap >= 4.0) ++t.in_time;
  else ++t.late;
}

}  // namespace

const std::vector<DetectorCandidate>& study_candidates() {
  using S = DetectorSignal;
  static const std::vector<DetectorCandidate> candidates{
      {"paper", "the paper's rule: quadratic over M 15, K 7 ahead, q 3, on the whole frame", extrapolate(1), S::whole_frame, false},
      {"persist3of3", "3 of the last 3 e_t over ULe instead of the extrapolation", persistence(3, 3, 1), S::whole_frame, false},
      {"persist6of10", "6 of the last 10 e_t over ULe", persistence(6, 10, 1), S::whole_frame, false},
      {"median5", "a running median of 5 before the paper's extrapolation", extrapolate(5), S::whole_frame, false},
      {"corridor", "the paper's rule on e_t over the corridor ahead", extrapolate(1), S::corridor, false},
      {"baseline", "the paper's rule on e_t's residual against the location's nominal baseline", extrapolate(1), S::whole_frame, true},
      {"median5+persist3of3", "median of 5, then 3 of 3", persistence(3, 3, 5), S::whole_frame, false},
      {"corridor+persist3of3", "corridor, 3 of 3", persistence(3, 3, 1), S::corridor, false},
      {"corridor+median5", "corridor, median of 5, the paper's extrapolation", extrapolate(5), S::corridor, false},
      {"corridor+median5+persist3of3", "corridor, median of 5, 3 of 3", persistence(3, 3, 5), S::corridor, false},
      {"baseline+median5+persist3of3", "baseline residual, median of 5, 3 of 3", persistence(3, 3, 5), S::whole_frame, true},
      {"corridor+baseline+median5+persist3of3", "corridor's residual against its baseline, median of 5, 3 of 3",
       persistence(3, 3, 5), S::corridor, true},
  };
  return candidates;
}

const DetectorCandidate* find_candidate(const std::string& name) {
  for (const DetectorCandidate& c : study_candidates())
    if (c.name == name) return &c;
  return nullptr;
}

DetectorSetup closed_loop_setup(const DetectorCandidate& candidate) {
  if (candidate.baseline)
    throw std::runtime_error("detector " + candidate.name + ": a study only (the supervisor has no route position for the baseline)");
  DetectorSetup setup;
  setup.rule = candidate.rule;
  setup.signal = candidate.signal;
  return setup;
}

std::map<char, detection::NominalBaseline> nominal_baselines(const std::vector<DriveSeries>& nominal, DetectorSignal signal,
                                                             double loop_length_m) {
  constexpr double kBin_m = 1.0;
  constexpr std::size_t kMinSamples = 20;
  std::map<char, std::vector<const DriveSeries*>> by_location;
  for (const DriveSeries& d : nominal)
    if (!d.ticks.empty()) by_location[d.location].push_back(&d);
  std::map<char, detection::NominalBaseline> out;
  for (const auto& [location, drives] : by_location) {
    // The road this location's drives cover, from the first drive's start (the shorter way
    // round the loop, so a stretch across s = 0 stays in one piece).
    const double origin = drives.front()->ticks.front().route_s_m;
    auto offset = [&](double s) {
      double o = s - origin;
      if (loop_length_m > 0.0) o -= loop_length_m * std::round(o / loop_length_m);
      return o;
    };
    double lo = 1e300, hi = -1e300;
    std::vector<double> all;
    for (const DriveSeries* d : drives)
      for (const SeriesTick& t : d->ticks) {
        lo = std::min(lo, offset(t.route_s_m));
        hi = std::max(hi, offset(t.route_s_m));
        all.push_back(signal == DetectorSignal::corridor ? t.corridor_error : t.error);
      }
    const std::size_t bins = std::min(detection::NominalBaseline::kMaxBins, static_cast<std::size_t>((hi - lo) / kBin_m) + 1);
    std::vector<std::vector<double>> samples(bins);
    for (const DriveSeries* d : drives)
      for (const SeriesTick& t : d->ticks) {
        const auto b = std::min(bins - 1, static_cast<std::size_t>((offset(t.route_s_m) - lo) / kBin_m));
        samples[b].push_back(signal == DetectorSignal::corridor ? t.corridor_error : t.error);
      }
    const double location_centre = median_of(all);
    auto spread_of = [&](const std::vector<double>& v, double centre) {
      std::vector<double> dev;
      dev.reserve(v.size());
      for (double x : v) dev.push_back(std::abs(x - centre));
      return std::max(1.4826 * median_of(dev), 0.05 * location_centre);
    };
    const double location_spread = spread_of(all, location_centre);
    std::vector<double> centre(bins), spread(bins);
    for (std::size_t b = 0; b < bins; ++b) {
      if (samples[b].size() < kMinSamples) {
        centre[b] = location_centre;
        spread[b] = location_spread;
      } else {
        centre[b] = median_of(samples[b]);
        spread[b] = spread_of(samples[b], centre[b]);
      }
    }
    detection::NominalBaseline baseline;
    double start = origin + lo;
    if (loop_length_m > 0.0) start = std::fmod(start + loop_length_m, loop_length_m);
    if (baseline.configure(start, kBin_m, centre, spread, loop_length_m) != base::Status::ok)
      throw std::runtime_error(std::string("nominal baseline of location ") + location + ": not configurable");
    out[location] = baseline;
  }
  return out;
}

RateEstimate rate_estimate(int events, double hours) {
  RateEstimate r;
  r.events = events;
  r.hours = hours;
  if (hours <= 0.0) return r;
  // Garwood: lo solves P(X >= k) = 0.025, hi solves P(X <= k) = 0.025.
  const double start = std::max(1.0, 2.0 * events + 10.0);
  const double lo = events == 0 ? 0.0 : solve_decreasing([&](double l) { return poisson_cdf(events - 1, l); }, 0.975, start);
  const double hi = solve_decreasing([&](double l) { return poisson_cdf(events, l); }, 0.025, start);
  r.lo = lo / hours;
  r.hi = hi / hours;
  return r;
}

std::map<char, double> calibrate(const DetectorCandidate& candidate, const std::vector<DriveSeries>& calibration,
                                 const std::map<char, detection::NominalBaseline>* baselines, double rate_per_hour,
                                 const executive::ArmingConfig& arming) {
  const ReplaySetup setup = setup_for(candidate, kPeakCollectionUle, baselines, arming);
  std::map<char, std::vector<double>> peaks;
  std::map<char, double> hours;
  std::map<char, int> drives;
  for (const DriveSeries& d : calibration) {
    const ReplayResult r = replay(d, setup);
    hours[d.location] += d.hours();
    ++drives[d.location];
    if (r.peak_statistic > -1e299) peaks[d.location].push_back(r.peak_statistic);
  }
  std::map<char, double> ule;
  for (const auto& [location, values] : peaks) {
    const auto fit = calibration::fit_gumbel(values);
    if (!fit) throw std::runtime_error(candidate.name + ", location " + std::string(1, location) + ": " + fit.error());
    const double block_hours = hours[location] / drives[location];
    ule[location] = calibration::level_for_rate(fit.value(), rate_per_hour, block_hours).value();
  }
  return ule;
}

StudyPoint measure(const DetectorCandidate& candidate, const std::map<char, double>& ule, const StudyDrives& drives,
                   const std::map<char, detection::NominalBaseline>* baselines, const executive::ArmingConfig& arming) {
  StudyPoint p;
  p.ule = ule;
  auto setup_of = [&](const DriveSeries& d) {
    const auto it = ule.find(d.location);
    if (it == ule.end()) throw std::runtime_error(candidate.name + ": no ULe for location " + std::string(1, d.location));
    return setup_for(candidate, it->second, baselines, arming);
  };
  int fires = 0, fired = 0;
  double hours = 0.0;
  for (const DriveSeries& d : drives.evaluation) {
    const ReplayResult r = replay(d, setup_of(d));
    fires += static_cast<int>(r.fires.size());
    fired += r.fires.empty() ? 0 : 1;
    hours += d.hours();
  }
  p.false_alarms = rate_estimate(fires, hours);
  p.false_alarms.drives = static_cast<int>(drives.evaluation.size());
  p.false_alarms.drives_fired = fired;
  for (const DriveSeries& d : drives.selection) count_first_trigger(p.selection, d, replay(d, setup_of(d)));
  for (const DriveSeries& d : drives.test1) count_first_trigger(p.test1, d, replay(d, setup_of(d)));
  return p;
}

std::vector<CandidateResult> run_study(const std::vector<DetectorCandidate>& candidates, const StudyDrives& drives,
                                       const StudyConfig& config) {
  std::map<DetectorSignal, std::map<char, detection::NominalBaseline>> baselines;
  for (const DetectorSignal s : {DetectorSignal::whole_frame, DetectorSignal::corridor})
    baselines[s] = nominal_baselines(drives.calibration, s, config.loop_length_m);
  std::vector<CandidateResult> results;
  for (const DetectorCandidate& c : candidates) {
    CandidateResult result;
    result.candidate = c;
    const auto* b = &baselines.at(c.signal);
    for (double rate : config.rates_per_hour) {
      StudyPoint p = measure(c, calibrate(c, drives.calibration, b, rate, config.arming), drives, b, config.arming);
      p.target_per_hour = rate;
      result.roc.push_back(p);
    }
    if (c.name == "paper" && !config.paper_ule.empty())
      result.paper_points.push_back(measure(c, config.paper_ule, drives, b, config.arming));
    // The calibration drives themselves at the product rate: how well the Gumbel tail holds there.
    StudyDrives self;
    self.evaluation = drives.calibration;
    result.calibration_check =
        measure(c, calibrate(c, drives.calibration, b, config.product_rate_per_hour, config.arming), self, b, config.arming).false_alarms;
    results.push_back(result);
  }
  return results;
}

int choose_product_default(const std::vector<CandidateResult>& results, double product_rate_per_hour) {
  int best = -1, best_in_time = -1;
  for (std::size_t i = 0; i < results.size(); ++i)
    for (const StudyPoint& p : results[i].roc) {
      if (p.target_per_hour != product_rate_per_hour || p.false_alarms.per_hour() > 1.0) continue;
      if (p.selection.in_time > best_in_time) {
        best = static_cast<int>(i);
        best_in_time = p.selection.in_time;
      }
    }
  return best;
}

}  // namespace erm::sim
