#include "sim/experiment/report.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iterator>
#include <limits>
#include <sstream>
#include <utility>

#include "runtime/host/cli/chart.hpp"
#include "runtime/host/cli/json_writer.hpp"
#include "runtime/host/cli/png_io.hpp"
#include "runtime/host/cli/summary_stats.hpp"
#include "sim/experiment/objective_map.hpp"

namespace erm::sim {
namespace {

std::size_t index_of(const std::vector<std::string>& names, const std::string& name) {
  return static_cast<std::size_t>(std::find(names.begin(), names.end(), name) - names.begin());
}

std::vector<double> trigger_distances(const std::vector<RunRecord>& records, const std::string& responder, bool bumper) {
  std::vector<double> out;
  for (const auto& r : records)
    if (r.responder == responder && r.triggered) out.push_back(bumper ? r.at_trigger.bumper_gap_m : r.at_trigger.centre_m);
  return out;
}

// The supervisor's tick, median over runs of each run's mean: {responding, monitoring} in us
// (the difference is the responder's step).
std::pair<double, double> tick_us_medians(const std::vector<RunRecord>& records, const std::string& responder) {
  std::vector<double> response_us, monitor_us;
  for (const auto& rec : records) {
    if (rec.responder != responder) continue;
    if (rec.triggered) response_us.push_back(rec.response_tick_us_mean);
    monitor_us.push_back(rec.monitor_tick_us_mean);
  }
  return {cli::summarize(response_us).median, cli::summarize(monitor_us).median};
}

// The paper's Table 1 for scenario i of this test: BO+GP's or random's success %.
double paper_success_pct(const CampaignConfig& config, std::size_t i, bool bo) {
  const PaperDefaults& p = config.scenarios[i].paper;
  if (manual_trigger(config.test)) return bo ? p.bo_30kmh_pct : p.random_30kmh_pct;
  return bo ? p.bo_20kmh_pct : p.random_20kmh_pct;
}

// Where the first trigger came, as bands of the bumper gap: the success rate of a band says
// what a responder can do from there (from a false alarm far out, success is mostly luck).
struct GapBand {
  const char* label;
  double below_m;
};
constexpr GapBand kGapBands[] = {{"< 2 m", 2.0}, {"2–4 m", 4.0}, {"4–8 m", 8.0}, {"8–20 m", 20.0}, {"≥ 20 m", std::numeric_limits<double>::infinity()}};
constexpr std::size_t kBandCount = std::size(kGapBands);

// successes / runs per band for `responder`; the last entry: the runs that never triggered.
std::vector<CellSummary> by_trigger_gap(const std::vector<RunRecord>& records, const std::string& responder) {
  std::vector<CellSummary> bands(kBandCount + 1);
  for (const auto& r : records) {
    if (r.responder != responder) continue;
    std::size_t band = kBandCount;
    if (r.triggered) {
      band = 0;
      while (r.at_trigger.bumper_gap_m >= kGapBands[band].below_m) ++band;
    }
    ++bands[band].runs;
    bands[band].successes += r.success ? 1 : 0;
  }
  return bands;
}

void write_gap_table(std::ostream& out, const std::vector<std::string>& responders,
                     const std::vector<RunRecord>& records) {
  out << "Successes / runs by the bumper gap at the first trigger:\n\n| responder | not triggered |";
  for (const auto& band : kGapBands) out << " " << band.label << " |";
  out << "\n|---|---|";
  for (std::size_t b = 0; b < kBandCount; ++b) out << "---|";
  out << "\n";
  for (const auto& r : responders) {
    const auto bands = by_trigger_gap(records, r);
    out << "| " << r << " | " << bands[kBandCount].successes << " / " << bands[kBandCount].runs << " |";
    for (std::size_t b = 0; b < kBandCount; ++b) out << " " << bands[b].successes << " / " << bands[b].runs << " |";
    out << "\n";
  }
}

// How the runs ended (sim/episode's EndRule): stopped in front of the obstacle, passed it, held
// up (still short of it when the episode's time ran out: braking on false alarms, a failure),
// or a collision with the obstacle or with anything else. "elapsed" appears only under the
// first campaign's rule, where the episode's end was a success.
void write_end_table(std::ostream& out, const std::vector<std::string>& responders,
                     const std::vector<RunRecord>& records) {
  out << "How the runs ended:\n\n"
         "| responder | runs | stopped in front | passed | held up | hit the obstacle | hit something else | time elapsed |\n"
         "|---|---|---|---|---|---|---|---|\n";
  for (const auto& responder : responders) {
    const RunEnds e = run_ends(records, responder);
    out << "| " << responder << " | " << e.runs << " | " << e.stopped << " | " << e.passed << " | " << e.held_up << " | "
        << e.hit_obstacle << " | " << e.hit_other << " | " << e.elapsed << " |\n";
  }
}

// Rounded to a whole number for a table; + 0.0 turns a -0 into 0.
double whole(double v) { return std::round(v) + 0.0; }

// "median (p25–p75), n" of a sorted sample, or "–".
std::string quartiles(const std::vector<double>& sorted) {
  if (sorted.empty()) return "–";
  const auto at = [&](double q) { return whole(cli::quantile_sorted(sorted, q)); };
  std::ostringstream s;
  s << std::fixed << std::setprecision(0) << at(0.5) << " (" << at(0.25) << "–" << at(0.75) << "), n = " << sorted.size();
  return s.str();
}

// The medians above compare different draws' mixtures; this compares like with like: for each
// held action that succeeded somewhere, in how many of the draws (scenario and replication) it
// shares with the pick its early rate was below the pick's, over all of them and over its
// successes. The method can only be led to an action whose rate is lower in the same draw.
void write_paired_table(std::ostream& out, const std::vector<HeldAction>& held, const HeldAction& pick,
                        const std::vector<RunRecord>& records) {
  out << "\nIn the same draws (scenario and replication), how often each held action that succeeded showed a lower "
         "early error-rate than the pick ("
      << pick.responder << "):\n\n"
                           "| held action | success % | shared draws | rate below the pick's | its successes | of them below the pick's |\n"
                           "|---|---|---|---|---|---|\n";
  for (const HeldAction& h : held) {
    if (h.success_pct <= 0.0 || h.responder == pick.responder) continue;
    const PairedWithPick p = compare_in_same_draws(records, h.responder, pick.responder);
    out << "| " << h.responder << " | " << std::fixed << std::setprecision(1) << h.success_pct << " | " << p.draws
        << " | " << p.below << " | " << p.successes << " | " << p.successes_below << " |\n";
  }
}

void write_early_rate_table(std::ostream& out, const CampaignSummary& s, const std::vector<RunRecord>& records) {
  out << "The error-rate early in the response (mean over its first " << kEarlySteps
      << " steps, per tick; median (25–75 %), runs), by outcome:\n\n"
         "| responder | success % | all | successes | failures |\n|---|---|---|---|---|\n";
  for (std::size_t j = 0; j < s.responders.size(); ++j) {
    const std::string& r = s.responders[j];
    out << "| " << r << " | " << std::fixed << std::setprecision(1) << s.average_pct[j] << " | "
        << quartiles(early_error_rates(records, r, -1)) << " | " << quartiles(early_error_rates(records, r, 1)) << " | "
        << quartiles(early_error_rates(records, r, 0)) << " |\n";
  }
  const auto held = held_actions(s, records);
  if (held.size() < 2) return;
  const HeldAction& pick = objective_pick(held);
  const HeldAction& best = most_successful(held);
  out << "\nAmong the " << held.size() << " held actions the objective's pick (the lowest median early error-rate) is "
      << pick.responder << ": rate " << std::setprecision(0) << pick.early_rate_p50 << ", success " << std::setprecision(1)
      << pick.success_pct << " %; the most successful is " << best.responder << ": success " << best.success_pct
      << " %, rate " << std::setprecision(0) << best.early_rate_p50 << ".\n";
  write_paired_table(out, held, pick, records);
}

void write_obstacle_share_table(std::ostream& out, const CampaignSummary& s) {
  out << "\nThe obstacle's share of the early error-rate: each run beside the same run with the camera blind "
         "to the obstacle (collisions as usual). Responders that do not read e_t (all but bo) drive the same path "
         "in both, so the difference is what the obstacle adds; the rest is the view changing as the car moves. "
         "Per tick, medians over the paired runs (both responses at least 3 steps); the share paired run by run:\n\n"
         "| responder | success % | runs | rate, seen | rate, obstacle unseen | obstacle's share: median (25–75 %) |\n"
         "|---|---|---|---|---|---|\n";
  for (const ObstacleShare& o : s.obstacle_shares) {
    const double success_pct = s.average_pct[index_of(s.responders, o.responder)];
    out << "| " << o.responder << " | " << std::fixed << std::setprecision(1) << success_pct << " | " << o.pairs
        << std::setprecision(0) << " | " << whole(o.seen_p50) << " | " << whole(o.unseen_p50) << " | "
        << whole(o.share_p50) << " (" << whole(o.share_p25) << "–" << whole(o.share_p75) << ") |\n";
  }
}

}  // namespace

RunEnds run_ends(const std::vector<RunRecord>& records, const std::string& responder) {
  RunEnds e;
  for (const auto& r : records) {
    if (r.responder != responder) continue;
    ++e.runs;
    if (r.end == "collision") ++(r.collision_with == "obstacle" ? e.hit_obstacle : e.hit_other);
    e.stopped += r.end == "stopped" ? 1 : 0;
    e.passed += r.end == "passed" ? 1 : 0;
    e.held_up += r.end == "held_up" ? 1 : 0;
    e.elapsed += r.end == "elapsed" ? 1 : 0;
  }
  return e;
}

TriggerShares trigger_shares(const std::vector<RunRecord>& records, const std::string& responder) {
  TriggerShares t;
  for (const auto& r : records) {
    if (r.responder != responder) continue;
    if (!r.triggered) ++t.none;
    else if (r.at_trigger.bumper_gap_m < 4.0) ++t.close;
    else if (r.at_trigger.bumper_gap_m < 20.0) ++t.target;
    else ++t.far;
  }
  return t;
}

std::optional<double> early_error_rate(const RunRecord& record) {
  if (record.response_errors.size() < 3) return std::nullopt;
  const std::size_t k = std::min(kEarlySteps, record.response_errors.size());
  return (record.response_errors[k - 1] - record.response_errors[0]) / static_cast<double>(k - 1);
}

std::vector<double> early_error_rates(const std::vector<RunRecord>& records, const std::string& responder, int outcome) {
  std::vector<double> out;
  for (const auto& r : records) {
    if (r.responder != responder) continue;
    if (outcome >= 0 && r.success != (outcome == 1)) continue;
    if (const auto rate = early_error_rate(r)) out.push_back(*rate);
  }
  std::sort(out.begin(), out.end());
  return out;
}

CampaignSummary summarise(const CampaignConfig& config, const std::vector<RunRecord>& records) {
  CampaignSummary s;
  for (const auto& sc : config.scenarios) s.scenario_ids.push_back(sc.id);
  s.responders = config.responders;
  s.cells.assign(s.scenario_ids.size(), std::vector<CellSummary>(s.responders.size()));
  for (const auto& r : records) {
    const auto row = static_cast<std::size_t>(std::find(s.scenario_ids.begin(), s.scenario_ids.end(), r.scenario_id) -
                                              s.scenario_ids.begin());
    CellSummary& cell = s.cells[row][index_of(s.responders, r.responder)];
    ++cell.runs;
    cell.successes += r.success ? 1 : 0;
    cell.triggered += r.triggered ? 1 : 0;
  }
  for (std::size_t j = 0; j < s.responders.size(); ++j) {
    double sum = 0.0;
    for (const auto& row : s.cells) sum += row[j].success_pct();
    s.average_pct.push_back(s.cells.empty() ? 0.0 : sum / static_cast<double>(s.cells.size()));
  }
  return s;
}

void print_table(std::ostream& out, const CampaignConfig& config, const CampaignSummary& s,
                 const std::vector<RunRecord>& records) {
  out << "Success % (Wilson 95 % interval), " << target_speed_kmh(config.test) << " km/h, "
      << (manual_trigger(config.test) ? "manual trigger" : "detector trigger (" + config.detector_name + ")") << "\n";
  out << std::left << std::setw(10) << "scenario";
  for (const auto& r : s.responders) out << std::setw(22) << r;
  out << "paper: BO+GP  random\n";
  double paper_sum[2] = {0.0, 0.0};
  for (std::size_t i = 0; i < s.scenario_ids.size(); ++i) {
    paper_sum[0] += paper_success_pct(config, i, true);
    paper_sum[1] += paper_success_pct(config, i, false);
    out << std::setw(10) << s.scenario_ids[i];
    for (std::size_t j = 0; j < s.responders.size(); ++j) {
      const CellSummary& c = s.cells[i][j];
      const Interval ci = wilson_95(c.successes, c.runs);
      std::ostringstream cell;
      cell << std::fixed << std::setprecision(0) << c.success_pct() << " (" << 100 * ci.lo << "-" << 100 * ci.hi << ") n="
           << c.runs;
      out << std::setw(22) << cell.str();
    }
    out << std::setw(14) << paper_success_pct(config, i, true) << paper_success_pct(config, i, false) << "\n";
  }
  out << std::setw(10) << "average";
  for (double a : s.average_pct) {
    std::ostringstream cell;
    cell << std::fixed << std::setprecision(1) << a;
    out << std::setw(22) << cell.str();
  }
  const double n = std::max<double>(1.0, static_cast<double>(s.scenario_ids.size()));
  out << std::fixed << std::setprecision(1) << std::setw(14) << paper_sum[0] / n << paper_sum[1] / n << "\n";
  for (const auto& r : s.responders) {
    const auto centre = cli::summarize(trigger_distances(records, r, false));
    const auto gap = cli::summarize(trigger_distances(records, r, true));
    const auto [response_us, monitor_us] = tick_us_medians(records, r);
    out << std::fixed << std::setprecision(1) << r << ": triggered " << centre.n << " runs; at trigger centre "
        << centre.median << " m (min " << centre.min << ", max " << centre.max << "), bumper gap " << gap.median
        << " m; tick " << std::setprecision(0) << response_us << " us responding vs " << monitor_us
        << " us monitoring (medians of run means: the difference is the responder's step)\n";
    const RunEnds e = run_ends(records, r);
    out << "  ended: " << e.stopped << " stopped in front, " << e.passed << " passed, " << e.held_up << " held up, "
        << e.hit_obstacle << " hit the obstacle, " << e.hit_other << " hit something else";
    if (e.elapsed > 0) out << ", " << e.elapsed << " time elapsed";
    out << "\n";
    if (manual_trigger(config.test)) continue;
    const TriggerShares t = trigger_shares(records, r);
    out << "  first triggers by bumper gap: " << t.close << " < 4 m, " << t.target << " 4-20 m, " << t.far
        << " >= 20 m, " << t.none << " none\n";
  }
  for (const ObstacleShare& o : s.obstacle_shares)
    out << std::setprecision(1) << o.responder << ": early error-rate " << o.seen_p50 << " per tick, " << o.unseen_p50
        << " with the obstacle unseen; the obstacle's share " << o.share_p50 << " (" << o.share_p25 << " to "
        << o.share_p75 << "), " << o.pairs << " runs\n";
}

void write_markdown(std::ostream& out, const CampaignConfig& config, const CampaignSummary& s,
                    const std::vector<RunRecord>& records) {
  if (!s.false_alarms.empty()) {
    write_false_alarms_markdown(out, s.false_alarms);
    return;
  }
  const auto paper_pct = [&](std::size_t i, bool bo) { return paper_success_pct(config, i, bo); };
  out << "| scenario |";
  for (const auto& r : s.responders) out << " " << r << " |";
  out << " paper: BO+GP | paper: random |\n|---|";
  for (std::size_t j = 0; j < s.responders.size() + 2; ++j) out << "---|";
  out << "\n";
  double paper_sum[2] = {0.0, 0.0};
  for (std::size_t i = 0; i < s.scenario_ids.size(); ++i) {
    out << "| " << s.scenario_ids[i] << " |";
    for (std::size_t j = 0; j < s.responders.size(); ++j) {
      const CellSummary& c = s.cells[i][j];
      const Interval ci = wilson_95(c.successes, c.runs);
      out << std::fixed << std::setprecision(0) << " " << c.success_pct() << " (" << 100 * ci.lo << "–" << 100 * ci.hi
          << ") |";
    }
    out << std::defaultfloat << std::setprecision(6) << " " << paper_pct(i, true) << " | " << paper_pct(i, false) << " |\n";
    paper_sum[0] += paper_pct(i, true);
    paper_sum[1] += paper_pct(i, false);
  }
  out << "| **average** |";
  for (double a : s.average_pct) out << std::fixed << std::setprecision(1) << " **" << a << "** |";
  const double n = std::max<double>(1.0, static_cast<double>(s.scenario_ids.size()));
  out << " **" << paper_sum[0] / n << "** | **" << paper_sum[1] / n << "** |";
  out << "\n\n";
  const char* trigger = manual_trigger(config.test) ? "manual" : "detector";
  for (const auto& r : s.responders) {
    const auto centre = cli::summarize(trigger_distances(records, r, false));
    const auto gap = cli::summarize(trigger_distances(records, r, true));
    std::size_t runs = 0;
    for (const auto& rec : records) runs += rec.responder == r ? 1 : 0;
    const auto [response_us, monitor_us] = tick_us_medians(records, r);
    out << std::setprecision(1) << "- " << r << ": " << centre.n << " of " << runs << " runs triggered (" << trigger
        << "); first trigger median " << centre.median << " m centre to centre (" << gap.median << " m bumper gap), range "
        << centre.min << "–" << centre.max << " m; tick " << std::setprecision(0) << response_us << " µs responding vs " << monitor_us
        << " µs monitoring (medians of run means)\n";
  }
  out << "\n";
  write_end_table(out, s.responders, records);
  out << "\n";
  write_early_rate_table(out, s, records);
  if (!s.obstacle_shares.empty()) write_obstacle_share_table(out, s);
  if (manual_trigger(config.test)) return;  // a manual trigger comes at one place for every run
  out << "\n";
  write_gap_table(out, s.responders, records);
}

void write_json(std::ostream& os, const CampaignConfig& config, const CampaignSummary& s,
                const std::vector<RunRecord>& records, double wall_s) {
  cli::JsonWriter json(os);
  // Builder chains are wrapped by hand: with no column limit clang-format would join them.
  // clang-format off
  json.begin_object().field("format", "erm-campaign/1").field("test", to_string(config.test)).field("speed_kmh", target_speed_kmh(config.test))
      .field("trigger", manual_trigger(config.test) ? "manual" : "detector").field("seed", config.seed)
      .field("model", config.model_path).field("wall_s", wall_s)
      .field("manual_trigger_distance_m", config.manual_trigger_distance_m)
      .field("end_rule", config.end_rule.passing_ends ? "paper" : "first-campaign")
      .field("detector", manual_trigger(config.test) ? "manual" : config.detector_name);
  // clang-format on
  // clang-format off
  json.key("actuators").begin_object().field("throttle_lag_s", config.vehicle.throttle_lag_s)
      .field("brake_lag_s", config.vehicle.brake_lag_s).field("steer_lag_s", config.vehicle.steer_lag_s)
      .field("max_steer_rate_radps", config.vehicle.max_steer_rate_radps).end_object();
  // clang-format on
  const bo::ResponderConfig& b = config.bo;
  // clang-format off
  json.key("bo_config").begin_object().field("first_action", bo::to_string(b.first_action))
      .field("length_scale", b.gp.kernel.length_scales[0]).field("smoothing_window", static_cast<std::uint64_t>(b.smoothing.window))
      .field("gp_mean", gp::to_string(b.gp.mean_kind)).field("centred_targets", b.centre_targets)
      .field("hold_ticks", static_cast<std::uint64_t>(b.hold_ticks))
      .field("fit_iterations", static_cast<std::uint64_t>(b.fit_hyperparameters ? b.fit_iterations : 0))
      .field("error_scale", b.error_scale).end_object();
  // clang-format on
  json.field("arming", config.arming.require_steady ? "steady" : "window-full")
      .field("camera_sees_obstacle", config.camera_sees_obstacle)
      .field("camera_sees_poles", config.camera_sees_poles);
  json.key("summary").begin_object();
  for (std::size_t j = 0; j < s.responders.size(); ++j) {
    const auto centre = cli::summarize(trigger_distances(records, s.responders[j], false));
    const auto gap = cli::summarize(trigger_distances(records, s.responders[j], true));
    // clang-format off
    json.key(s.responders[j]).begin_object().field("success_pct", s.average_pct[j])
        .field("trigger_centre_m_p50", centre.median).field("trigger_bumper_gap_m_p50", gap.median);
    // clang-format on
    const auto rates = early_error_rates(records, s.responders[j], -1);
    json.field("early_error_rate_p50", rates.empty() ? 0.0 : cli::quantile_sorted(rates, 0.5));
    const TriggerShares t = trigger_shares(records, s.responders[j]);
    // clang-format off
    json.key("first_triggers").begin_object().field("none", t.none).field("under_4m", t.close).field("4_to_20m", t.target)
        .field("20m_or_more", t.far).end_object();
    // clang-format on
    json.end_object();
  }
  json.end_object();
  if (const auto held = held_actions(s, records); !held.empty()) {
    const HeldAction& pick = objective_pick(held);
    json.field("objective_pick", pick.responder).field("most_successful_held", most_successful(held).responder);
    json.key("paired_with_pick").begin_array();
    for (const HeldAction& h : held) {
      if (h.responder == pick.responder) continue;
      const PairedWithPick p = compare_in_same_draws(records, h.responder, pick.responder);
      // clang-format off
      json.begin_object().field("responder", h.responder).field("shared_draws", p.draws).field("rate_below_pick", p.below)
          .field("successes", p.successes).field("successes_below_pick", p.successes_below).end_object();
      // clang-format on
    }
    json.end_array();
  }
  if (!s.false_alarms.empty()) {
    json.key("false_alarms").begin_array();
    for (const FalseAlarms& f : s.false_alarms)
      // clang-format off
      json.begin_object().field("approach", f.label).field("drives", f.drives).field("fired", f.fired)
          .field("fired_pct", f.fired_pct()).field("responses", f.responses).field("hours", f.hours).field("per_hour", f.per_hour())
          .field("first_fire_centre_m_p50", f.first_fire_centre_m_p50).end_object();
    // clang-format on
    json.end_array();
  }
  if (!s.obstacle_shares.empty()) {
    json.key("obstacle_share").begin_array();
    for (const ObstacleShare& o : s.obstacle_shares)
      // clang-format off
      json.begin_object().field("responder", o.responder).field("runs", o.pairs).field("early_rate_seen_p50", o.seen_p50)
          .field("early_rate_unseen_p50", o.unseen_p50).field("share_p25", o.share_p25).field("share_p50", o.share_p50)
          .field("share_p75", o.share_p75).end_object();
    // clang-format on
    json.end_array();
  }
  json.key("scenarios").begin_array();
  for (std::size_t i = 0; i < s.scenario_ids.size(); ++i) {
    json.begin_object().field("id", s.scenario_ids[i]);
    json.key("paper").begin_object().field("bo_pct", paper_success_pct(config, i, true)).field("random_pct", paper_success_pct(config, i, false)).end_object();
    for (std::size_t j = 0; j < s.responders.size(); ++j) {
      const CellSummary& c = s.cells[i][j];
      const Interval ci = wilson_95(c.successes, c.runs);
      // clang-format off
      json.key(s.responders[j]).begin_object().field("success_pct", c.success_pct()).field("successes", c.successes)
          .field("runs", c.runs).field("triggered", c.triggered).field("wilson95_lo_pct", 100 * ci.lo)
          .field("wilson95_hi_pct", 100 * ci.hi).end_object();
      // clang-format on
    }
    json.end_object();
  }
  json.end_array();
  json.key("runs").begin_array();
  for (const auto& r : records) {
    // clang-format off
    json.begin_object().field("scenario", r.scenario_id).field("responder", r.responder)
        .field("replication", static_cast<std::uint64_t>(r.replication)).field("success", r.success).field("end", r.end)
        .field("collision_with", r.collision_with).field("collision_speed_mps", r.collision_speed_mps)
        .field("triggered", r.triggered).field("responses", r.responses)
        .field("trigger_tick", static_cast<std::uint64_t>(r.trigger_tick))
        .field("last_trigger_centre_m", r.last_trigger_distance.centre_m)
        .field("trigger_centre_m", r.at_trigger.centre_m).field("trigger_bumper_gap_m", r.at_trigger.bumper_gap_m)
        .field("min_clearance_m", std::isfinite(r.min_clearance_m) ? r.min_clearance_m : -1.0)
        .field("response_tick_us_mean", r.response_tick_us_mean).field("response_tick_us_max", r.response_tick_us_max)
        .field("monitor_tick_us_mean", r.monitor_tick_us_mean)
        .field("ticks", static_cast<std::uint64_t>(r.ticks));
    // clang-format on
    json.key("response_errors").begin_array();
    for (double e : r.response_errors) json.value(e);
    json.end_array().end_object();
  }
  json.end_array().end_object();
}

void draw_response_figure(const std::string& path, int scenario_id, const CampaignConfig& config,
                          const std::vector<RunRecord>& records) {
  constexpr int kW = 620, kH = 300;
  cli::RgbImage image(2 * kW, kH + 24, {245, 245, 245});
  cli::draw_text(image, 8, 8,
                 "Scenario " + std::to_string(scenario_id) + ": error and its rate over the response, median and 25-75 % band",
                 {30, 30, 30});
  const cli::Rgb colours[] = {{210, 40, 40}, {40, 80, 220}, {40, 150, 60}, {200, 120, 20}, {130, 60, 170}};
  for (int panel = 0; panel < 2; ++panel) {
    struct Curve {
      std::vector<double> steps, lo, mid, hi;
    };
    std::vector<Curve> curves;
    double y_lo = std::numeric_limits<double>::infinity(), y_hi = -y_lo;
    for (const auto& responder : config.responders) {
      Curve c;
      for (std::size_t step = panel; step < 30; ++step) {
        std::vector<double> v;
        for (const auto& r : records)
          if (r.scenario_id == scenario_id && r.responder == responder && r.response_errors.size() > step) {
            const double e = r.response_errors[step];
            v.push_back(panel == 0 ? e : e - r.response_errors[step - 1]);
          }
        if (v.empty()) break;
        std::sort(v.begin(), v.end());
        c.steps.push_back(static_cast<double>(step + 1));
        c.lo.push_back(cli::quantile_sorted(v, 0.25));
        c.mid.push_back(cli::quantile_sorted(v, 0.5));
        c.hi.push_back(cli::quantile_sorted(v, 0.75));
        y_lo = std::min(y_lo, c.lo.back());
        y_hi = std::max(y_hi, c.hi.back());
      }
      curves.push_back(c);
    }
    if (!std::isfinite(y_lo)) y_lo = 0.0, y_hi = 1.0;
    cli::Chart chart(image, panel * kW, 24, kW, kH, {1.0, 30.0}, {panel == 0 ? 0.0 : y_lo, y_hi * 1.05});
    chart.frame(panel == 0 ? "error" : "error rate per tick", "response step", panel == 0 ? "e" : "de");
    for (std::size_t k = 0; k < curves.size(); ++k) {
      const cli::Rgb c = colours[k % 5];
      const cli::Rgb light{static_cast<std::uint8_t>((c.r + 3 * 255) / 4), static_cast<std::uint8_t>((c.g + 3 * 255) / 4),
                           static_cast<std::uint8_t>((c.b + 3 * 255) / 4)};
      chart.band(curves[k].steps, curves[k].lo, curves[k].hi, light);
    }
    for (std::size_t k = 0; k < curves.size(); ++k) {
      chart.line(curves[k].steps, curves[k].mid, colours[k % 5]);
      chart.legend(static_cast<int>(k), config.responders[k], colours[k % 5]);
    }
    if (panel == 1) chart.horizontal(0.0, {90, 90, 90}, true);
  }
  cli::write_png(path, image);
}

}  // namespace erm::sim
