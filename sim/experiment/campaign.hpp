#pragma once
// The experiment campaign: every (scenario, responder, replication) of one test, run on several
// threads (one VAE per thread), and what the paper's Table 1 reports about them.

#include <functional>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "sim/experiment/closed_loop.hpp"
#include "sim/scenario/paper_test.hpp"

namespace erm::sim {

struct CampaignConfig {
  std::vector<Scenario> scenarios;
  std::vector<std::string> responders;  // e.g. bo, random, none
  PaperTest test = PaperTest::test1;    // and with it the speed and the trigger
  int replications = 0;                 // per scenario and responder; 0 = the paper's (Table D2)
  std::uint64_t seed = 1;
  unsigned jobs = 2;
  std::string model_path;                   // .ermq or .safetensors, loaded once per thread
  std::map<char, double> ule;               // per location (Test 1)
  DetectorSetup detector{};                 // RunSpec's: the rule and signal ULe applies to
  std::string detector_name = "paper";      // for the reports: paper, product or a study candidate
  bo::ResponderConfig bo{};                 // the GP-UCB responder's free choices
  double manual_trigger_distance_m = -1.0;  // Test 2; negative: each scenario file's
  EndRule end_rule = EndRule::paper();      // RunSpec's
  executive::ArmingConfig arming{};         // RunSpec's
  VehicleParams vehicle{};                  // RunSpec's
  bool camera_sees_obstacle = true;         // RunSpec's
  bool camera_sees_poles = true;            // RunSpec's
};

// Runs in a fixed order (scenario, responder, replication) whatever the thread count; `progress`
// is called from the calling thread with the number of finished runs.
std::vector<RunRecord> run_campaign(const CampaignConfig& config, const std::function<void(std::size_t, std::size_t)>& progress);

int replications_of(const CampaignConfig& config, const Scenario& scenario);

// Calls work(k, model) for k = 0 .. count - 1 on `jobs` threads, each thread with its own model
// loaded from `model_path`; `progress(done, count)` from the calling thread. The first failure
// stops the rest and is thrown again as std::runtime_error.
void run_with_models(std::size_t count, unsigned jobs, const std::string& model_path,
                     const std::function<void(std::size_t, ErrorModel&)>& work,
                     const std::function<void(std::size_t, std::size_t)>& progress);

// The spec of one run of the campaign (the same for run_campaign and for re-running a run to
// plot it).
RunSpec run_spec(const CampaignConfig& config, const Scenario& scenario, const std::string& responder, int replication);

// Wilson score interval for k successes in n trials at 95 %: {lo, hi} as fractions.
struct Interval {
  double lo = 0.0, hi = 0.0;
};
Interval wilson_95(int successes, int trials);

}  // namespace erm::sim
