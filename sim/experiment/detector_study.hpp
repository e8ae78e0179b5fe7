#pragma once
// The detector study (issue 28): which detector a vehicle can live with. Every candidate -- the
// paper's rule and the families beyond it -- is calibrated on nominal drives only, to a rate of
// false alarms per hour (a Gumbel fit of the per-drive maxima of its own statistic, per
// location: algorithms/calibration/block_maxima.hpp), then measured on drives the calibration
// never saw: false alarms per hour on nominal drives of another seed, and where it first fires
// on obstacle drives. Sweeping the calibration's rate traces each candidate's ROC; the paper's
// ULe (Burr III, rho = 0.995) is one more point on the paper rule's.

#include <map>
#include <string>
#include <vector>

#include "algorithms/detection/nominal_baseline.hpp"
#include "sim/experiment/detector_replay.hpp"
#include "sim/experiment/drive_series.hpp"

namespace erm::sim {

struct DetectorCandidate {
  std::string name;                  // e.g. "corridor+median5+persist3of3"
  std::string help;                  // one line: what it adds to the paper's rule
  detection::DetectorConfig rule{};  // ULe ignored: calibrated per location
  executive::DetectorSignal signal = executive::DetectorSignal::whole_frame;
  bool baseline = false;  // residuals against the location's nominal baseline
};

// The product default: the candidate the study's rule chose (choose_product_default; its
// thresholds are the file's ule_product). erm-ecu.conf sets the same detector.
inline std::string product_detector_name() { return "corridor+persist3of3"; }

// The families of the study, the paper's rule first.
const std::vector<DetectorCandidate>& study_candidates();
const DetectorCandidate* find_candidate(const std::string& name);  // null if none has that name
// The closed loop's setup for a candidate; a baseline candidate throws (the supervisor has no
// route position to look the baseline up with: a study only).
DetectorSetup closed_loop_setup(const DetectorCandidate& candidate);

// The nominal baseline of every location, from nominal drives: per 1 m of the road, the median
// of the signal and its spread (1.4826 x the median absolute deviation, at least 5 % of the
// location's median); bins with fewer than 20 samples take the location's own values.
std::map<char, detection::NominalBaseline> nominal_baselines(const std::vector<DriveSeries>& nominal,
                                                             executive::DetectorSignal signal, double loop_length_m);

// Where a drive first fired, by bumper gap (the paper's "detected in time" is 4-20 m).
struct FirstTriggers {
  int drives = 0, far = 0 /* >= 20 m */, in_time = 0 /* 4-20 m */, late = 0 /* < 4 m */, never = 0;
  double in_time_pct() const { return drives ? 100.0 * in_time / drives : 0.0; }
};

struct RateEstimate {
  int events = 0;
  double hours = 0.0;
  double per_hour() const { return hours > 0.0 ? events / hours : 0.0; }
  double lo = 0.0, hi = 0.0;  // exact (Garwood) 95 % interval, per hour
  int drives = 0, drives_fired = 0;
};
RateEstimate rate_estimate(int events, double hours);

struct StudyPoint {
  double target_per_hour = 0.0;  // the calibration's (0 for the paper's ULe)
  std::map<char, double> ule;    // per location
  RateEstimate false_alarms;     // on the evaluation's nominal drives
  FirstTriggers selection;       // on the obstacle drives that choose the default
  FirstTriggers test1;           // on Test 1's own drives (reported, never used to choose)
};

struct CandidateResult {
  DetectorCandidate candidate;
  std::vector<StudyPoint> roc;           // one per calibration rate, ascending
  std::vector<StudyPoint> paper_points;  // the paper rule only: its thresholds file's ULe
  RateEstimate calibration_check;        // at the product rate, on the calibration drives themselves
};

struct StudyDrives {
  std::vector<DriveSeries> calibration, evaluation, selection, test1;
};

struct StudyConfig {
  std::vector<double> rates_per_hour;  // the ROC's calibration targets
  double product_rate_per_hour = 0.5;  // what the product default is calibrated to
  std::map<char, double> paper_ule;    // the thresholds file's (Burr III, rho = 0.995)
  double loop_length_m = 0.0;
  executive::ArmingConfig arming{};
};

// Calibrates `candidate` to `rate` on the calibration drives: ULe per location.
std::map<char, double> calibrate(const DetectorCandidate& candidate, const std::vector<DriveSeries>& calibration,
                                 const std::map<char, detection::NominalBaseline>* baselines, double rate_per_hour,
                                 const executive::ArmingConfig& arming);

// Measures one candidate with given thresholds on every evaluation set.
StudyPoint measure(const DetectorCandidate& candidate, const std::map<char, double>& ule, const StudyDrives& drives,
                   const std::map<char, detection::NominalBaseline>* baselines, const executive::ArmingConfig& arming);

std::vector<CandidateResult> run_study(const std::vector<DetectorCandidate>& candidates, const StudyDrives& drives,
                                       const StudyConfig& config);

// The product default, by the rule stated before the final run: among the candidates calibrated
// to the product rate whose evaluation false-alarm rate is <= 1 an hour, the one with the most
// selection drives first triggered at 4-20 m (ties: the earlier, simpler, candidate). Returns
// its index into `results`, or -1 when none qualifies.
int choose_product_default(const std::vector<CandidateResult>& results, double product_rate_per_hour);

}  // namespace erm::sim
