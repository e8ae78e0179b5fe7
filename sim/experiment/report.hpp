#pragma once
// What a campaign reports, in the paper's Table 1 layout: success % per scenario and
// responder with Wilson 95 % intervals, and their average over scenarios; where the trigger
// happened (centre to centre and bumper gap); the responders' compute time per step; and the
// Figure 3 analogue (e_t and its rate over the response, median and 25-75 % band, per
// responder, for one scenario).

#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "sim/experiment/campaign.hpp"
#include "sim/experiment/false_alarms.hpp"

namespace erm::sim {

struct CellSummary {
  int successes = 0, runs = 0, triggered = 0;
  double success_pct() const { return runs ? 100.0 * successes / runs : 0.0; }
};

// What the obstacle adds to the early error-rate the method sees (objective_map.hpp's
// obstacle_shares): one responder's runs beside the same runs with the camera blind to the
// obstacle. Rates per tick; share = seen - unseen, paired run by run.
struct ObstacleShare {
  std::string responder;
  int pairs = 0;  // runs whose response, seen and unseen, lasted at least 3 steps
  double seen_p50 = 0.0, unseen_p50 = 0.0;
  double share_p25 = 0.0, share_p50 = 0.0, share_p75 = 0.0;
};

struct CampaignSummary {
  std::vector<int> scenario_ids;
  std::vector<std::string> responders;
  std::vector<std::vector<CellSummary>> cells;  // [scenario][responder]
  std::vector<double> average_pct;              // per responder, mean over scenarios
  std::vector<ObstacleShare> obstacle_shares;   // empty unless the study ran (--obstacle-share)
  std::vector<FalseAlarms> false_alarms;        // empty unless the study ran (--false-alarms)
};

CampaignSummary summarise(const CampaignConfig& config, const std::vector<RunRecord>& records);

// How one responder's runs ended (sim/episode's EndRule, RunRecord::end).
struct RunEnds {
  int runs = 0, stopped = 0, passed = 0, held_up = 0, hit_obstacle = 0, hit_other = 0, elapsed = 0;
};
RunEnds run_ends(const std::vector<RunRecord>& records, const std::string& responder);

// Where one responder's first triggers came, by bumper gap: issue 17's target is >= 80 % of
// them within 4-20 m (close: < 4 m, far: >= 20 m, none: never triggered).
struct TriggerShares {
  int close = 0, target = 0, far = 0, none = 0;
};
TriggerShares trigger_shares(const std::vector<RunRecord>& records, const std::string& responder);

// What the method's objective saw early in a response: per run of `responder` whose (last)
// response lasted at least 3 steps, the mean error-rate over its first kEarlySteps steps,
// (e_k - e_1) / (k - 1) with k = min(kEarlySteps, steps); ascending. outcome: 1 successes only,
// 0 failures only, -1 both. METHOD.md section 5 minimises the rate, so if the runs that succeed
// show the higher rate, the objective points away from what avoids the obstacle.
inline constexpr std::size_t kEarlySteps = 10;
// One run's early rate; none when its response was shorter than 3 steps.
std::optional<double> early_error_rate(const RunRecord& record);
std::vector<double> early_error_rates(const std::vector<RunRecord>& records, const std::string& responder, int outcome);

void print_table(std::ostream& out, const CampaignConfig& config, const CampaignSummary& summary,
                 const std::vector<RunRecord>& records);
// Table 1 as a Markdown table (success % and Wilson 95 % interval per cell, the averages), then
// one line per responder on where the first trigger happened, a table of how the successes
// ended, one of the error-rate early in the response by outcome, and (detector trigger) one of
// successes by the bumper gap at the first trigger.
void write_markdown(std::ostream& out, const CampaignConfig& config, const CampaignSummary& summary,
                    const std::vector<RunRecord>& records);
void write_json(std::ostream& out, const CampaignConfig& config, const CampaignSummary& summary,
                const std::vector<RunRecord>& records, double wall_s);
// Figure 3's analogue for `scenario_id` as a PNG.
void draw_response_figure(const std::string& path, int scenario_id, const CampaignConfig& config,
                          const std::vector<RunRecord>& records);

}  // namespace erm::sim
