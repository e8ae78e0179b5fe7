#pragma once
// The objective study: which fixed actions avoid the obstacle, and what the method's objective
// says of each. A campaign with responders hold:A1:A2 (one action held through the response)
// gives, per held action, its success % and the median early error-rate of its runs
// (report.hpp's early_error_rates); METHOD.md section 5 steers towards the lowest rate, so the
// method can only find the actions that avoid the obstacle if low rates go with success.
// Spearman's rank correlation over the held actions says which way the objective points, and
// the map draws both over the action square.

#include <span>
#include <string>
#include <vector>

#include "sim/experiment/report.hpp"

namespace erm::sim {

struct HeldAction {
  double a1 = 0.0, a2 = 0.0;  // METHOD.md section 6: a1 brake (0) .. throttle (1), a2 left (0) .. right (1)
  double success_pct = 0.0;   // average over the campaign's scenarios, as Table 1
  double early_rate_p50 = 0.0;
};

// The campaign's hold:A1:A2 responders, in the campaign's order.
std::vector<HeldAction> held_actions(const CampaignSummary& summary, const std::vector<RunRecord>& records);

// Spearman's rank correlation of x and y (ties get their mean rank); 0 for fewer than three
// points or a constant sample.
double spearman(std::span<const double> x, std::span<const double> y);

// Two panels over the action square: success % and the median early error-rate per held action.
void draw_objective_map(const std::string& path, const std::vector<HeldAction>& held);

}  // namespace erm::sim
