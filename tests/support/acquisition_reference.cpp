#include "tests/support/acquisition_reference.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <nlopt.hpp>
#include <numeric>
#include <vector>

namespace erm::test {

double reference_ucb(const bo::ResponseGp& gp, double beta, const bo::ActionPoint& a) {
  const auto p = gp.predict(a).value();
  return -p.mean + std::sqrt(beta * p.variance);
}

namespace {

struct Objective {
  const bo::ResponseGp* gp;
  double beta;
};

double negated_ucb(const std::vector<double>& x, std::vector<double>& /*gradient: unused*/, void* data) {
  const auto* o = static_cast<const Objective*>(data);
  return -reference_ucb(*o->gp, o->beta, {x[0], x[1]});
}

}  // namespace

ReferenceMaximum reference_maximum(bo::ResponseGp& gp, double beta, std::size_t g, std::size_t polish_starts) {
  // Grid values through the batch call (fast); the polish uses the single-point one.
  std::vector<bo::ActionPoint> grid(g * g);
  for (std::size_t i = 0; i < g; ++i) {
    for (std::size_t j = 0; j < g; ++j) {
      grid[i * g + j] = {static_cast<double>(i) / static_cast<double>(g - 1),
                         static_cast<double>(j) / static_cast<double>(g - 1)};
    }
  }
  std::vector<double> mean(grid.size()), variance(grid.size()), value(grid.size());
  (void)gp.predict_batch(grid, mean, variance);
  for (std::size_t k = 0; k < grid.size(); ++k) value[k] = -mean[k] + std::sqrt(beta * variance[k]);

  std::vector<std::size_t> order(grid.size());
  std::iota(order.begin(), order.end(), 0);
  const std::size_t starts = std::min(polish_starts, order.size());
  std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(starts), order.end(),
                    [&](std::size_t a, std::size_t b) { return value[a] > value[b]; });

  ReferenceMaximum best;
  best.at = grid[order[0]];
  best.value = value[order[0]];
  best.range = best.value - *std::min_element(value.begin(), value.end());

  Objective objective{&gp, beta};
  for (std::size_t s = 0; s < starts; ++s) {
    nlopt::opt opt(nlopt::LN_BOBYQA, 2);
    opt.set_lower_bounds({0.0, 0.0});
    opt.set_upper_bounds({1.0, 1.0});
    opt.set_min_objective(negated_ucb, &objective);
    opt.set_xtol_abs(1e-12);
    opt.set_ftol_abs(1e-15);
    opt.set_maxeval(2000);
    opt.set_initial_step(0.5 / static_cast<double>(g - 1));
    std::vector<double> x{grid[order[s]][0], grid[order[s]][1]};
    double f = 0.0;
    try {
      opt.optimize(x, f);
    } catch (const std::exception&) {
      continue;  // NLopt's roundoff-limited exits throw; the grid point stands
    }
    if (-f > best.value) {
      best.value = -f;
      best.at = {x[0], x[1]};
    }
  }
  return best;
}

}  // namespace erm::test
