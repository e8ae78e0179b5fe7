#pragma once
// The detector's false alarms on nominal drives (issue 17): each scenario's own approach driven
// by the policy with the camera blind to the obstacle (Simulator::hide_obstacle_from_camera) and
// no response (responder "none"), so the detector sees only the nominal town. A drive "fired"
// if the detector triggered anywhere on the approach, from the start until the car reaches the
// obstacle's place (where the unseen obstacle ends the run). Per scenario and pooled per
// location, as the thresholds are per location.

#include <ostream>
#include <string>
#include <vector>

#include "sim/experiment/campaign.hpp"

namespace erm::sim {

struct FalseAlarms {
  std::string label;  // "scenario 3 (B)" or "location B"
  int drives = 0, fired = 0;
  int responses = 0;                     // every false alarm, a drive's second and later ones too
  double hours = 0.0;                    // nominal driving, simulated
  double first_fire_centre_m_p50 = 0.0;  // along the lane, centre to centre; 0 if none fired
  double fired_pct() const { return drives ? 100.0 * fired / drives : 0.0; }
  double per_hour() const { return hours > 0.0 ? responses / hours : 0.0; }
};

// Rows per scenario, then per location, then "all"; from the records of a campaign whose
// camera did not see the obstacle (CampaignConfig::camera_sees_obstacle = false).
std::vector<FalseAlarms> false_alarms(const CampaignConfig& config, const std::vector<RunRecord>& records);

// The target of issue 17: at most 5 % of nominal drives fire anywhere on the approach; issue 28's
// for a vehicle: at most 1 false alarm per hour of nominal driving.
inline constexpr double kFalseAlarmTargetPct = 5.0;
inline constexpr double kFalseAlarmTargetPerHour = 1.0;

void write_false_alarms_markdown(std::ostream& out, const std::vector<FalseAlarms>& rows);
void print_false_alarms(std::ostream& out, const std::vector<FalseAlarms>& rows);

}  // namespace erm::sim
