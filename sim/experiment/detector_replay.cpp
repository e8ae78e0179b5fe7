#include "sim/experiment/detector_replay.hpp"

#include <algorithm>
#include <stdexcept>

namespace erm::sim {

double detector_input(const DriveSeries& drive, std::size_t k, const ReplaySetup& setup) {
  const SeriesTick& t = drive.ticks[k];
  const double signal = setup.signal == executive::DetectorSignal::corridor ? t.corridor_error : t.error;
  if (setup.baselines == nullptr) return signal;
  const auto it = setup.baselines->find(drive.location);
  if (it == setup.baselines->end()) throw std::runtime_error(std::string("no nominal baseline for location ") + drive.location);
  return it->second.residual(signal, t.route_s_m).value();
}

ReplayResult replay(const DriveSeries& drive, const ReplaySetup& setup) {
  detection::EmergencyDetector detector;
  if (detector.configure(setup.rule) != base::Status::ok) throw std::runtime_error("replay: invalid detector configuration");
  executive::DetectorArming arming;
  arming.configure(setup.arming, setup.rule.window_size);
  ReplayResult result;
  bool responding = false;
  std::size_t step = 0;
  for (std::size_t k = 0; k < drive.ticks.size(); ++k) {
    // Supervisor::tick's order: a finished response hands back first, the detector steps
    // unless responding, the arming rule observes, then a firing while armed starts a response.
    if (responding && step >= setup.response_steps) {
      detector.reset();
      responding = false;
    }
    detection::Detection d{};
    if (!responding) {
      const auto r = detector.step(detector_input(drive, k, setup));
      if (r.ok()) d = r.value();
    }
    const bool armed = arming.observe(!responding, drive.ticks[k].speed_mps);
    if (!responding && armed && d.ready && result.fires.empty())
      result.peak_statistic = std::max(result.peak_statistic, d.margin + setup.rule.ule);
    if (!responding && armed && d.fired) {
      result.fires.push_back(static_cast<std::uint32_t>(k));
      responding = true;
      step = 0;
    }
    if (responding) ++step;
  }
  return result;
}

}  // namespace erm::sim
