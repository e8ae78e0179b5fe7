#include "sim/experiment/false_alarms.hpp"

#include <chrono>
#include <iomanip>
#include <map>

#include "runtime/host/cli/summary_stats.hpp"

namespace erm::sim {
namespace {

struct Tally {
  int drives = 0, fired = 0, responses = 0;
  double hours = 0.0;
  std::vector<double> first_fire_m;
  FalseAlarms row(std::string label) const {
    return {std::move(label), drives, fired, responses, hours, cli::summarize(first_fire_m).median};
  }
  void add(const RunRecord& r) {
    ++drives;
    responses += r.responses;
    hours += static_cast<double>(r.ticks) * std::chrono::duration<double>(hal::kTickPeriod).count() / 3600.0;
    if (!r.triggered) return;
    ++fired;
    first_fire_m.push_back(r.at_trigger.along_lane_m);
  }
};

}  // namespace

std::vector<FalseAlarms> false_alarms(const CampaignConfig& config, const std::vector<RunRecord>& records) {
  std::map<int, char> location_of;
  for (const Scenario& s : config.scenarios) location_of[s.id] = s.location;
  std::map<int, Tally> per_scenario;
  std::map<char, Tally> per_location;
  Tally all;
  for (const RunRecord& r : records) {
    per_scenario[r.scenario_id].add(r);
    per_location[location_of[r.scenario_id]].add(r);
    all.add(r);
  }
  std::vector<FalseAlarms> rows;
  for (const auto& [id, tally] : per_scenario)
    rows.push_back(tally.row("scenario " + std::to_string(id) + " (" + std::string(1, location_of[id]) + ")"));
  for (const auto& [location, tally] : per_location) rows.push_back(tally.row("location " + std::string(1, location)));
  rows.push_back(all.row("all"));
  return rows;
}

void write_false_alarms_markdown(std::ostream& out, const std::vector<FalseAlarms>& rows) {
  out << "| approach | drives | fired | fired % (Wilson 95 %) | first firing, median m before the obstacle's place |\n"
         "|---|---|---|---|---|\n";
  for (const FalseAlarms& r : rows) {
    const Interval ci = wilson_95(r.fired, r.drives);
    out << "| " << r.label << " | " << r.drives << " | " << r.fired << " | " << std::fixed << std::setprecision(0)
        << r.fired_pct() << " (" << 100 * ci.lo << "–" << 100 * ci.hi << ") | " << std::setprecision(1) << r.per_hour()
        << " (" << r.responses << " in " << std::setprecision(2) << r.hours << " h) | ";
    if (r.fired > 0) out << std::setprecision(1) << r.first_fire_centre_m_p50;
    else out << "–";
    out << " |\n";
  }
}

void print_false_alarms(std::ostream& out, const std::vector<FalseAlarms>& rows) {
  out << "False alarms on nominal drives (obstacle unseen, no response; targets <= " << kFalseAlarmTargetPct << " % of drives, <= "
      << kFalseAlarmTargetPerHour << " an hour)\n";
  for (const FalseAlarms& r : rows) {
    out << std::left << std::setw(16) << r.label << std::right << std::fixed << std::setprecision(1) << std::setw(6)
        << r.fired_pct() << " %  (" << r.fired << " of " << r.drives << "), " << r.per_hour() << " an hour (" << r.responses
        << " in " << std::setprecision(2) << r.hours << " h)" << std::setprecision(1);
    if (r.fired > 0) out << ", first firing median " << r.first_fire_centre_m_p50 << " m before the obstacle's place";
    out << "\n";
  }
}

}  // namespace erm::sim
