#include "sim/experiment/campaign.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "hal/base/message_text.hpp"
#include "runtime/host/model_io/observation_loader.hpp"
#include "sim/experiment/responder_registry.hpp"

namespace erm::sim {

int replications_of(const CampaignConfig& config, const Scenario& scenario) {
  if (config.replications > 0) return config.replications;
  return config.test == PaperTest::test2 ? scenario.paper.replications_30kmh : scenario.paper.replications_20kmh;
}

RunSpec run_spec(const CampaignConfig& config, const Scenario& scenario, const std::string& responder, int replication) {
  RunSpec spec;
  spec.scenario = &scenario;
  spec.seed = config.seed;
  spec.replication = static_cast<std::uint32_t>(replication);
  spec.target_speed_kmh = target_speed_kmh(config.test);
  spec.trigger = manual_trigger(config.test) ? TriggerMode::manual : TriggerMode::detector;
  if (spec.trigger == TriggerMode::detector) {
    const auto it = config.ule.find(scenario.location);
    if (it == config.ule.end())
      throw std::runtime_error(scenario.source + ": no ULe for location " + std::string(1, scenario.location) + " in the thresholds");
    spec.ule = it->second;
  }
  spec.detector = config.detector;
  spec.responder = responder;
  spec.bo = config.bo;
  spec.manual_trigger_distance_m = config.manual_trigger_distance_m;
  spec.end_rule = config.end_rule;
  spec.arming = config.arming;
  spec.vehicle = config.vehicle;
  spec.camera_sees_obstacle = config.camera_sees_obstacle;
  spec.camera_sees_poles = config.camera_sees_poles;
  return spec;
}

std::vector<RunRecord> run_campaign(const CampaignConfig& config, const std::function<void(std::size_t, std::size_t)>& progress) {
  // An unknown name fails now, not in a worker after the runs before it.
  for (const auto& responder : config.responders)
    if (responder_registry().find(responder) == nullptr)
      throw std::runtime_error("unknown responder " + base::quote(responder) + " (" + responder_registry().names() + ")");
  std::vector<RunSpec> specs;
  for (const Scenario& s : config.scenarios)
    for (const auto& responder : config.responders)
      for (int r = 0; r < replications_of(config, s); ++r) specs.push_back(run_spec(config, s, responder, r));
  std::vector<RunRecord> records(specs.size());
  run_with_models(
      specs.size(), config.jobs, config.model_path,
      [&](std::size_t k, ErrorModel& model) { records[k] = run_closed_loop(specs[k], model); }, progress);
  return records;
}

void run_with_models(std::size_t count, unsigned jobs, const std::string& model_path,
                     const std::function<void(std::size_t, ErrorModel&)>& work,
                     const std::function<void(std::size_t, std::size_t)>& progress) {
  // Workers take the next item by index, so results land in the callers' order.
  std::atomic<std::size_t> next{0}, done{0};
  std::atomic<bool> failed{false};
  std::mutex failure_mutex;
  std::string failure;
  auto worker = [&] {
    try {
      auto model = model_io::load_observation_model(model_path);
      for (std::size_t k = next++; k < count && !failed; k = next++) {
        work(k, *model);
        ++done;
      }
    } catch (const std::exception& e) {
      const std::lock_guard<std::mutex> lock(failure_mutex);
      failure = e.what();
      failed = true;
    }
  };
  std::vector<std::thread> threads;
  for (unsigned j = 0; j < std::max(1u, jobs); ++j) threads.emplace_back(worker);
  while (done < count && !failed) {
    progress(done, count);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  for (auto& t : threads) t.join();
  if (failed) throw std::runtime_error(failure);
  progress(count, count);
}

Interval wilson_95(int successes, int trials) {
  if (trials <= 0) return {0.0, 1.0};
  const double z = 1.959963984540054, n = trials, p = successes / n;
  const double centre = (p + z * z / (2 * n)) / (1 + z * z / n);
  const double half = z / (1 + z * z / n) * std::sqrt(p * (1 - p) / n + z * z / (4 * n * n));
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

}  // namespace erm::sim
