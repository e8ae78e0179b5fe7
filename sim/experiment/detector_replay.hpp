#pragma once
// A detector replayed over a recorded drive (drive_series.hpp), as the supervisor would run it
// in that closed loop: the same detector and arming classes, the same cycle -- monitoring, a
// firing while armed starts a response of N ticks (the detector frozen), then the window is
// cleared and must refill -- so the study can try many rules and thresholds on the same drives
// without re-rendering them. Exact up to the first response (the trajectory does not depend on
// the detector before it); after it the recorded drive goes on as the policy drove it, which is
// what "none" does (tests/unit/test_detector_study.cpp compares with the supervisor).

#include <cstdint>
#include <map>
#include <vector>

#include "algorithms/detection/emergency_detector.hpp"
#include "algorithms/detection/nominal_baseline.hpp"
#include "runtime/executive/detector_arming.hpp"
#include "runtime/executive/supervisor_config.hpp"
#include "sim/experiment/drive_series.hpp"

namespace erm::sim {

struct ReplaySetup {
  detection::DetectorConfig rule{};  // with the ULe to replay
  executive::DetectorSignal signal = executive::DetectorSignal::whole_frame;
  executive::ArmingConfig arming{};
  std::size_t response_steps = 30;
  // Residuals against a location's nominal baseline instead of the signal itself (per location;
  // null: none).
  const std::map<char, detection::NominalBaseline>* baselines = nullptr;
};

struct ReplayResult {
  std::vector<std::uint32_t> fires;  // ticks on which a response started
  // The largest statistic (margin + ULe) on an armed monitoring tick before the first firing:
  // the drive fires (at least once) exactly when it exceeds ULe.
  double peak_statistic = -1e300;
};

// The detector's input on tick k: the signal, or its residual.
double detector_input(const DriveSeries& drive, std::size_t k, const ReplaySetup& setup);

ReplayResult replay(const DriveSeries& drive, const ReplaySetup& setup);

}  // namespace erm::sim
