#include "sim/experiment/objective_map.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <tuple>
#include <utility>

#include "algorithms/bo/responder_registry.hpp"
#include "runtime/host/cli/png_io.hpp"
#include "runtime/host/cli/summary_stats.hpp"

namespace erm::sim {
namespace {

std::vector<double> distinct_sorted(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  return v;
}

// White to `full` as t goes 0 to 1.
cli::Rgb shade(double t, cli::Rgb full) {
  const double c = std::clamp(t, 0.0, 1.0);
  const auto mix = [&](std::uint8_t f) { return static_cast<std::uint8_t>(std::lround(255.0 + c * (f - 255.0))); };
  return {mix(full.r), mix(full.g), mix(full.b)};
}

// One panel over the action square: a value per held action, shaded from white (lo) to `full`
// (hi) and printed in its cell.
struct SquarePanel {
  const char* title;
  std::vector<double> values;  // one per held action, in `held`'s order
  cli::Rgb full;
  double lo = 0.0, hi = 0.0;
};

void draw_action_square(const std::string& path, const char* title, const std::vector<HeldAction>& held,
                        const std::vector<SquarePanel>& panels) {
  std::vector<double> a1s, a2s;
  for (const auto& h : held) {
    a1s.push_back(h.a1);
    a2s.push_back(h.a2);
  }
  a1s = distinct_sorted(a1s);
  a2s = distinct_sorted(a2s);
  constexpr int kCell = 64, kLeft = 90, kTop = 60, kGap = 70;
  const int grid_w = kCell * static_cast<int>(a2s.size()), grid_h = kCell * static_cast<int>(a1s.size());
  const int count = static_cast<int>(panels.size());
  cli::RgbImage image(std::max(count * (kLeft + grid_w) + (count - 1) * kGap, 840), kTop + grid_h + 50, {245, 245, 245});
  cli::draw_text(image, 8, 8, title, {30, 30, 30});
  for (int panel = 0; panel < count; ++panel) {
    const SquarePanel& p = panels[static_cast<std::size_t>(panel)];
    const int x0 = kLeft + panel * (kLeft + grid_w + kGap);
    cli::draw_text(image, x0, kTop - 30, p.title, {30, 30, 30});
    for (std::size_t k = 0; k < held.size(); ++k) {
      // Rows: a1 from full throttle (top) to full brake (bottom); columns: a2 from left to right.
      const auto row = static_cast<int>(a1s.end() - std::find(a1s.begin(), a1s.end(), held[k].a1)) - 1;
      const auto col = static_cast<int>(std::find(a2s.begin(), a2s.end(), held[k].a2) - a2s.begin());
      const int x = x0 + col * kCell, y = kTop + row * kCell;
      const double value = p.values[k];
      cli::fill_rect(image, x + 1, y + 1, kCell - 2, kCell - 2, shade(p.hi > p.lo ? (value - p.lo) / (p.hi - p.lo) : 0.0, p.full));
      char text[16];
      std::snprintf(text, sizeof text, "%.0f", value);
      cli::draw_text(image, x + 8, y + kCell / 2 - 4, text, {20, 20, 20}, 2);
    }
    for (std::size_t c = 0; c < a2s.size(); ++c) {
      char label[16];
      std::snprintf(label, sizeof label, "%.2g", a2s[c]);
      cli::draw_text(image, x0 + static_cast<int>(c) * kCell + kCell / 2 - 8, kTop + grid_h + 6, label, {30, 30, 30});
    }
    for (std::size_t r = 0; r < a1s.size(); ++r) {
      char label[16];
      std::snprintf(label, sizeof label, "%.2g", a1s[a1s.size() - 1 - r]);
      cli::draw_text(image, x0 - 30, kTop + static_cast<int>(r) * kCell + kCell / 2 - 4, label, {30, 30, 30});
    }
    cli::draw_text(image, x0, kTop + grid_h + 24, "a2: 0 full left .. 1 full right", {30, 30, 30});
    cli::draw_text(image, x0 - kLeft + 4, kTop - 14, "a1: 1 throttle", {30, 30, 30});
    cli::draw_text(image, x0 - kLeft + 4, kTop + grid_h - 2, "0 brake", {30, 30, 30});
  }
  cli::write_png(path, image);
}

// The lowest and highest of the values, with 0 inside the range (rates can be negative).
std::pair<double, double> range_with_zero(std::initializer_list<const std::vector<double>*> sets) {
  double lo = 0.0, hi = 0.0;
  for (const auto* v : sets)
    for (double x : *v) {
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
  return {lo, hi};
}

}  // namespace

std::vector<HeldAction> held_actions(const CampaignSummary& summary, const std::vector<RunRecord>& records) {
  std::vector<HeldAction> out;
  for (std::size_t j = 0; j < summary.responders.size(); ++j) {
    hal::Action action;
    if (!bo::parse_held_action(summary.responders[j], action)) continue;
    HeldAction h;
    h.responder = summary.responders[j];
    h.a1 = action.a1;
    h.a2 = action.a2;
    h.success_pct = summary.average_pct[j];
    const auto rates = early_error_rates(records, summary.responders[j], -1);
    h.early_rate_p50 = rates.empty() ? 0.0 : cli::quantile_sorted(rates, 0.5);
    out.push_back(h);
  }
  return out;
}

const HeldAction& objective_pick(const std::vector<HeldAction>& held) {
  return *std::min_element(held.begin(), held.end(),
                           [](const HeldAction& a, const HeldAction& b) { return a.early_rate_p50 < b.early_rate_p50; });
}

const HeldAction& most_successful(const std::vector<HeldAction>& held) {
  return *std::max_element(held.begin(), held.end(),
                           [](const HeldAction& a, const HeldAction& b) { return a.success_pct < b.success_pct; });
}

PairedWithPick compare_in_same_draws(const std::vector<RunRecord>& records, const std::string& held,
                                     const std::string& pick) {
  PairedWithPick out;
  for (const RunRecord& h : records) {
    const auto held_rate = h.responder == held ? early_error_rate(h) : std::nullopt;
    if (!held_rate) continue;
    for (const RunRecord& p : records) {
      if (p.responder != pick || p.scenario_id != h.scenario_id || p.replication != h.replication) continue;
      const auto pick_rate = early_error_rate(p);
      if (!pick_rate) break;
      const bool below = *held_rate < *pick_rate;
      ++out.draws;
      out.below += below ? 1 : 0;
      out.successes += h.success ? 1 : 0;
      out.successes_below += h.success && below ? 1 : 0;
      break;
    }
  }
  return out;
}

std::vector<ObstacleShare> obstacle_shares(const CampaignSummary& summary, const std::vector<RunRecord>& seen,
                                           const std::vector<RunRecord>& unseen) {
  if (seen.size() != unseen.size()) throw std::invalid_argument("obstacle_shares: the two campaigns differ in size");
  for (std::size_t k = 0; k < seen.size(); ++k)
    if (seen[k].scenario_id != unseen[k].scenario_id || seen[k].responder != unseen[k].responder ||
        seen[k].replication != unseen[k].replication)
      throw std::invalid_argument("obstacle_shares: run " + std::to_string(k) + " is not the same spec in both campaigns");
  std::vector<ObstacleShare> out;
  for (const std::string& responder : summary.responders) {
    std::vector<double> with, without, share;
    for (std::size_t k = 0; k < seen.size(); ++k) {
      if (seen[k].responder != responder) continue;
      const auto a = early_error_rate(seen[k]), b = early_error_rate(unseen[k]);
      if (!a || !b) continue;
      with.push_back(*a);
      without.push_back(*b);
      share.push_back(*a - *b);
    }
    ObstacleShare s;
    s.responder = responder;
    s.pairs = static_cast<int>(share.size());
    if (!share.empty()) {
      for (auto* v : {&with, &without, &share}) std::sort(v->begin(), v->end());
      s.seen_p50 = cli::quantile_sorted(with, 0.5);
      s.unseen_p50 = cli::quantile_sorted(without, 0.5);
      s.share_p25 = cli::quantile_sorted(share, 0.25);
      s.share_p50 = cli::quantile_sorted(share, 0.5);
      s.share_p75 = cli::quantile_sorted(share, 0.75);
    }
    out.push_back(s);
  }
  return out;
}

void draw_objective_map(const std::string& path, const std::vector<HeldAction>& held) {
  SquarePanel success{"success %", {}, {40, 150, 60}, 0.0, 100.0};
  SquarePanel rate{"early error-rate per tick", {}, {210, 40, 40}};
  for (const auto& h : held) {
    success.values.push_back(h.success_pct);
    rate.values.push_back(h.early_rate_p50);
  }
  std::tie(rate.lo, rate.hi) = range_with_zero({&rate.values});
  draw_action_square(path,
                     "Held actions: success % (green) and median error-rate of the first 10 response steps (red: higher, "
                     "the method seeks the lowest)",
                     held, {success, rate});
}

void draw_obstacle_share_map(const std::string& path, const std::vector<HeldAction>& held,
                             const std::vector<ObstacleShare>& shares) {
  SquarePanel view{"rate with the obstacle unseen", {}, {210, 40, 40}};
  SquarePanel obstacle{"added by the obstacle", {}, {210, 40, 40}};
  for (const auto& h : held) {
    const auto it = std::find_if(shares.begin(), shares.end(), [&](const ObstacleShare& o) { return o.responder == h.responder; });
    if (it == shares.end()) throw std::invalid_argument("draw_obstacle_share_map: no share for " + h.responder);
    view.values.push_back(it->unseen_p50);
    obstacle.values.push_back(it->share_p50);
  }
  // One scale for both panels, so their parts of the rate compare at a glance.
  std::tie(view.lo, view.hi) = range_with_zero({&view.values, &obstacle.values});
  obstacle.lo = view.lo;
  obstacle.hi = view.hi;
  draw_action_square(path,
                     "Held actions: the early error-rate in two parts, per tick, medians (same scale): the view "
                     "changing without the obstacle, and what the obstacle adds",
                     held, {view, obstacle});
}

}  // namespace erm::sim
