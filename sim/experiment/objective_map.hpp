#pragma once
// The objective study: which fixed actions avoid the obstacle, and what the method's objective
// says of each. A campaign with responders hold:A1:A2 (one action held through the response)
// gives, per held action, its success % and the median early error-rate of its runs
// (report.hpp's early_error_rates); METHOD.md section 5 steers towards the lowest rate, so the
// method can only find the actions that avoid the obstacle if low rates go with success. The
// objective's pick (the held action of the lowest rate) beside the most successful one says
// whether they do, and the map draws both figures over the action square.

#include <string>
#include <vector>

#include "sim/experiment/report.hpp"

namespace erm::sim {

struct HeldAction {
  std::string responder;      // hold:A1:A2
  double a1 = 0.0, a2 = 0.0;  // METHOD.md section 6: a1 brake (0) .. throttle (1), a2 left (0) .. right (1)
  double success_pct = 0.0;   // average over the campaign's scenarios, as Table 1
  double early_rate_p50 = 0.0;
};

// The campaign's hold:A1:A2 responders, in the campaign's order.
std::vector<HeldAction> held_actions(const CampaignSummary& summary, const std::vector<RunRecord>& records);

// The objective's pick (the lowest early_rate_p50) and the most successful held action (the
// first of equals in both); precondition: `held` is not empty.
const HeldAction& objective_pick(const std::vector<HeldAction>& held);
const HeldAction& most_successful(const std::vector<HeldAction>& held);

// Paired by draw: `held`'s runs against `pick`'s with the same scenario and replication (the
// same obstacle placement, lighting and camera noise: the draw depends on the seed and the
// replication, not on the responder). draws: pairs where both runs have an early rate; below:
// those where `held`'s rate is lower; successes, successes_below: the same over `held`'s
// successful runs.
struct PairedWithPick {
  int draws = 0, below = 0, successes = 0, successes_below = 0;
};
PairedWithPick compare_in_same_draws(const std::vector<RunRecord>& records, const std::string& held,
                                     const std::string& pick);

// The obstacle's share of the early error-rate, per responder of `summary`: `seen[k]` beside
// `unseen[k]`, the same spec run with the camera blind to the obstacle (the same campaign config
// but for camera_sees_obstacle, so run_campaign's fixed order pairs them). With a manual trigger
// a responder that does not read e_t (all but bo) drives the same path in both, so the
// difference is the obstacle's alone; the rest of the rate is the view changing as the car moves.
// Throws std::invalid_argument when the two lists do not pair up.
std::vector<ObstacleShare> obstacle_shares(const CampaignSummary& summary, const std::vector<RunRecord>& seen,
                                           const std::vector<RunRecord>& unseen);

// Two panels over the action square: success % and the median early error-rate per held action.
void draw_objective_map(const std::string& path, const std::vector<HeldAction>& held);
// Two panels on one scale: per held action, the median early rate with the obstacle unseen (the
// view changing as the car moves) and the obstacle's share (`shares` must cover every one).
void draw_obstacle_share_map(const std::string& path, const std::vector<HeldAction>& held,
                             const std::vector<ObstacleShare>& shares);

}  // namespace erm::sim
