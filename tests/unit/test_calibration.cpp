#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <numbers>
#include <random>
#include <span>
#include <string_view>
#include <vector>

#include "algorithms/calibration/block_maxima.hpp"
#include "algorithms/calibration/burr.hpp"
#include "algorithms/calibration/distribution.hpp"
#include "algorithms/calibration/lognormal.hpp"
#include "algorithms/calibration/mle_fit.hpp"
#include "algorithms/calibration/normal.hpp"
#include "algorithms/calibration/params.hpp"
#include "algorithms/calibration/threshold.hpp"

using namespace erm::calibration;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

Params burr(double c, double d, double loc, double scale) {
  Params p;
  p.c = c;
  p.d = d;
  p.loc = loc;
  p.scale = scale;
  return p;
}

Params lognormal(double s, double loc, double scale) {
  Params p;
  p.s = s;
  p.loc = loc;
  p.scale = scale;
  return p;
}

// The paper's fit of nominal errors (METHOD.md section 4).
const Params kPaperBurr3 = burr(16.926, 1.115, -0.103, 25.985);

// A uniform draw in (0, 1) from the top 53 bits, so samples are the same on every standard library
// (std::uniform_real_distribution's algorithm is implementation-defined).
double uniform_open(std::mt19937_64& generator) {
  return (static_cast<double>(generator() >> 11) + 0.5) * 0x1p-53;
}

std::vector<double> draw(Distribution distribution, const Params& params, std::size_t n,
                         std::uint64_t seed) {
  std::mt19937_64 generator(seed);
  std::vector<double> sample(n);
  for (double& x : sample) x = sample_from_uniform(distribution, params, uniform_open(generator));
  return sample;
}

// Adaptive Simpson quadrature: an integrator independent of every closed form under test.
double simpson(const std::function<double(double)>& f, double a, double b, double fa, double fm,
               double fb, double whole, double tolerance, int depth) {
  const double m = 0.5 * (a + b);
  const double lm = 0.5 * (a + m);
  const double rm = 0.5 * (m + b);
  const double flm = f(lm);
  const double frm = f(rm);
  const double left = (m - a) / 6.0 * (fa + 4.0 * flm + fm);
  const double right = (b - m) / 6.0 * (fm + 4.0 * frm + fb);
  if (depth <= 0 || std::abs(left + right - whole) <= 15.0 * tolerance) {
    return left + right + (left + right - whole) / 15.0;
  }
  return simpson(f, a, m, fa, flm, fm, left, 0.5 * tolerance, depth - 1) +
         simpson(f, m, b, fm, frm, fb, right, 0.5 * tolerance, depth - 1);
}

double integrate(const std::function<double(double)>& f, double a, double b, double tolerance) {
  const double fa = f(a);
  const double fm = f(0.5 * (a + b));
  const double fb = f(b);
  return simpson(f, a, b, fa, fm, fb, (b - a) / 6.0 * (fa + 4.0 * fm + fb), tolerance, 50);
}

// sup_x |F_a(x) - F_b(x)|, evaluated at the 0.1 % ... 99.9 % quantiles of b (where the mass is).
double ks_distance(Distribution distribution, const Params& a, const Params& b) {
  double distance = 0.0;
  for (int i = 1; i < 1000; ++i) {
    const double x = ppf(distribution, b, i / 1000.0);
    distance = std::max(distance, std::abs(cdf(distribution, a, x) - cdf(distribution, b, x)));
  }
  return distance;
}

struct Case {
  Distribution distribution;
  Params params;
};

// A plain Nelder-Mead minimiser (reflect 1, expand 2, contract 1/2, shrink 1/2), independent of
// NLopt and of the fit's log coordinates and closed-form steps, to audit where the fit stopped.
std::vector<double> nelder_mead(const std::function<double(const std::vector<double>&)>& f,
                                std::vector<double> start, int iterations) {
  const std::size_t n = start.size();
  std::vector<std::vector<double>> simplex(n + 1, start);
  for (std::size_t i = 0; i < n; ++i) simplex[i + 1][i] *= 1.05;
  std::vector<double> values(n + 1);
  for (std::size_t i = 0; i <= n; ++i) values[i] = f(simplex[i]);
  const auto along = [&](const std::vector<double>& from, const std::vector<double>& to, double t) {
    std::vector<double> point(n);
    for (std::size_t k = 0; k < n; ++k) point[k] = from[k] + t * (to[k] - from[k]);
    return point;
  };
  for (int it = 0; it < iterations; ++it) {
    std::vector<std::size_t> order(n + 1);
    for (std::size_t i = 0; i <= n; ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](auto a, auto b) { return values[a] < values[b]; });
    const std::size_t best = order.front();
    const std::size_t worst = order.back();
    std::vector<double> centroid(n, 0.0);
    for (std::size_t i = 0; i < n; ++i) {  // all but the worst
      for (std::size_t k = 0; k < n; ++k) centroid[k] += simplex[order[i]][k];
    }
    for (double& x : centroid) x /= static_cast<double>(n);
    const std::vector<double> reflected = along(centroid, simplex[worst], -1.0);
    const double f_reflected = f(reflected);
    if (f_reflected < values[best]) {
      const std::vector<double> expanded = along(centroid, simplex[worst], -2.0);
      const double f_expanded = f(expanded);
      simplex[worst] = f_expanded < f_reflected ? expanded : reflected;
      values[worst] = std::min(f_expanded, f_reflected);
    } else if (f_reflected < values[order[n - 1]]) {
      simplex[worst] = reflected;
      values[worst] = f_reflected;
    } else {
      const std::vector<double> contracted = along(centroid, simplex[worst], 0.5);
      const double f_contracted = f(contracted);
      if (f_contracted < values[worst]) {
        simplex[worst] = contracted;
        values[worst] = f_contracted;
      } else {
        for (std::size_t i = 0; i <= n; ++i) {
          if (i == best) continue;
          simplex[i] = along(simplex[best], simplex[i], 0.5);
          values[i] = f(simplex[i]);
        }
      }
    }
  }
  const auto best = std::min_element(values.begin(), values.end()) - values.begin();
  return simplex[static_cast<std::size_t>(best)];
}

// One representative per family: the paper's Burr III; a Burr XII and a log-normal of similar
// location and spread, so that all three look like reconstruction errors of ~25 on the 0-255 scale.
const Case kCases[] = {
    {Distribution::burr3, kPaperBurr3},
    {Distribution::burr12, burr(3.0, 2.0, 5.0, 20.0)},
    {Distribution::lognorm, lognormal(0.25, 10.0, 15.0)},
};

}  // namespace

TEST_CASE("normal quantile matches reference values", "[calibration]") {
  // References from Wichura's AS241 (Python's statistics.NormalDist.inv_cdf), ~1e-16 relative.
  CHECK(normal_quantile(0.5) == 0.0);
  CHECK(normal_quantile(0.975) == Approx(1.959963984540054).epsilon(1e-14));
  CHECK(normal_quantile(0.025) == Approx(-1.959963984540054).epsilon(1e-14));
  CHECK(normal_quantile(0.995) == Approx(2.5758293035489).epsilon(1e-14));
  CHECK(normal_quantile(0.999) == Approx(3.090232306167813).epsilon(1e-14));
  CHECK(normal_quantile(0.6) == Approx(0.2533471031357998).epsilon(1e-14));
  CHECK(normal_quantile(1e-10) == Approx(-6.361340902404056).epsilon(1e-14));
  CHECK(normal_quantile(1e-300) == Approx(-37.0470962993612).epsilon(1e-13));
  CHECK(normal_quantile(0.0) == -kInf);
  CHECK(normal_quantile(1.0) == kInf);
  CHECK(std::isnan(normal_quantile(-0.1)));
  CHECK(std::isnan(normal_quantile(kNaN)));

  // Round trip through std::erfc over 300 decades of the lower tail and the upper half. Phi's
  // relative condition number is ~x^2 in the tail (d ln Phi / d ln|x| ~ x^2), so a quantile right
  // to its last bits returns p to within a few ulps times 1 + x^2.
  for (double p = 1e-300; p < 0.5; p *= 10.0) {
    const double x = normal_quantile(p);
    CHECK(std::abs(normal_cdf(x) - p) <=
          8.0 * std::numeric_limits<double>::epsilon() * (1.0 + x * x) * p);
  }
  for (const double p : {0.5, 0.7, 0.9, 0.99, 0.999999}) {
    CHECK(normal_cdf(normal_quantile(p)) == Approx(p).epsilon(1e-15));
  }
}

TEST_CASE("closed forms at hand-computed points", "[calibration]") {
  // Burr III, c = 2, d = 3, at x' = (x - loc)/scale = 2 (loc = 1, scale = 0.5, x = 2):
  //   F = (1 + 2^-2)^-3 = 1.25^-3 = 0.512;
  //   pdf = c d x'^-3 (1 + x'^-2)^-4 / scale = 6/8 * 0.4096 / 0.5 = 0.6144.
  const Burr3 b3{2.0, 3.0, 1.0, 0.5};
  CHECK(b3.cdf(2.0) == Approx(0.512).epsilon(1e-15));
  CHECK(b3.pdf(2.0) == Approx(0.6144).epsilon(1e-15));
  // Burr XII, c = 2, d = 3, at x' = 1: F = 1 - 2^-3 = 0.875; pdf = c d (1 + 1)^-4 = 0.375.
  const Burr12 b12{2.0, 3.0, 0.0, 1.0};
  CHECK(b12.cdf(1.0) == Approx(0.875).epsilon(1e-15));
  CHECK(b12.pdf(1.0) == Approx(0.375).epsilon(1e-15));
  // Log-normal: the median is loc + scale; at loc + scale e^s, F = Phi(1) = 0.8413447460685429.
  const LogNormal ln{0.4, 10.0, 15.0};
  CHECK(ln.ppf(0.5) == 25.0);
  CHECK(ln.cdf(10.0 + 15.0 * std::exp(0.4)) == Approx(0.8413447460685429).epsilon(1e-14));
  // pdf at the median: 1/(x' s sqrt(2 pi)) / scale with x' = 1.
  CHECK(ln.pdf(25.0) ==
        Approx(1.0 / (0.4 * std::sqrt(2.0 * std::numbers::pi) * 15.0)).epsilon(1e-14));
}

TEST_CASE("the paper's Burr III gives ULe = 35.65 at rho = 0.995", "[calibration]") {
  // By hand: x' = (rho^(-1/d) - 1)^(-1/c) = (0.995^(-1/1.115) - 1)^(-1/16.926)
  //            = (1.0045057... - 1)^(-0.0590807...) = exp(5.40257... * 0.0590807...) = 1.375997...
  //   ULe = loc + scale x' = -0.103 + 25.985 * 1.375997 = 35.6523.
  const Result<double> ule = quantile(Distribution::burr3, kPaperBurr3, 0.995);
  REQUIRE(ule.ok());
  CHECK(*ule == Approx(35.65).margin(0.01));
  CHECK(cdf(Distribution::burr3, kPaperBurr3, *ule) == Approx(0.995).epsilon(1e-14));
}

TEST_CASE("pdf integrates to the cdf", "[calibration]") {
  const Case cases[] = {
      kCases[0],
      kCases[1],
      kCases[2],
      {Distribution::burr3, burr(2.0, 0.5, 0.0, 1.0)},    // heavy right tail
      {Distribution::burr12, burr(0.9, 3.0, 0.0, 1.0)},   // J-shaped (c < 1): pdf infinite at loc
      {Distribution::lognorm, lognormal(1.5, 0.0, 1.0)},  // strongly skewed
  };
  for (const Case& c : cases) {
    const auto density = [&](double x) { return std::exp(logpdf(c.distribution, c.params, x)); };
    const double edges[] = {1e-6, 0.01, 0.1, 0.5, 0.9, 0.99, 1.0 - 1e-6};
    for (std::size_t i = 0; i + 1 < std::size(edges); ++i) {
      const double a = ppf(c.distribution, c.params, edges[i]);
      const double b = ppf(c.distribution, c.params, edges[i + 1]);
      INFO(to_string(c.distribution) << " on [" << a << ", " << b << "]");
      CHECK(integrate(density, a, b, 1e-12) ==
            Approx(cdf(c.distribution, c.params, b) - cdf(c.distribution, c.params, a))
                .margin(1e-10));
    }
  }
}

TEST_CASE("cdf inverts ppf from deep tail to deep tail", "[calibration]") {
  const double qs[] = {1e-12, 1e-8, 1e-4, 0.01, 0.1, 0.3, 0.5,
                       0.7, 0.9, 0.99, 0.995, 0.9999, 1.0 - 1e-8};
  for (const Case& c : kCases) {
    for (const double q : qs) {
      const double x = ppf(c.distribution, c.params, q);
      INFO(to_string(c.distribution) << " q = " << q << " x = " << x);
      // 1e-12 relative to the smaller tail probability, plus the rounding of q itself near 1.
      const double tolerance =
          1e-12 * std::min(q, 1.0 - q) + 4.0 * std::numeric_limits<double>::epsilon() * q;
      CHECK(std::abs(cdf(c.distribution, c.params, x) - q) <= tolerance);
    }
    CHECK(ppf(c.distribution, c.params, 0.0) == c.params.loc);
    CHECK(ppf(c.distribution, c.params, 1.0) == kInf);
    CHECK(std::isnan(ppf(c.distribution, c.params, 1.5)));
  }
}

TEST_CASE("tails stay finite and match their asymptotes", "[calibration]") {
  // Burr III near loc: (1 + x'^-c)^-d-1 -> x'^(c(d+1)), so pdf -> (c d / scale) x'^(c d - 1). With
  // the paper's c = 16.9 and x' = 1e-30 a direct x'^-c would be 1e507, i.e. inf.
  const Params p3 = burr(kPaperBurr3.c, kPaperBurr3.d, 0.0,
                         kPaperBurr3.scale);  // loc 0: x' = 1e-30 representable
  const double x3 = p3.scale * 1e-30;
  const double z3 = x3 / p3.scale;
  CHECK(std::isfinite(logpdf(Distribution::burr3, p3, x3)));
  CHECK(
      logpdf(Distribution::burr3, p3, x3) ==
      Approx(std::log(p3.c * p3.d / p3.scale) + (p3.c * p3.d - 1.0) * std::log(z3)).epsilon(1e-12));
  // Burr XII far out: pdf -> (c d / scale) x'^(-c d - 1); x'^c = 1e600 would overflow.
  const Params p12 = burr(3.0, 2.0, 0.0, 1.0);
  CHECK(logpdf(Distribution::burr12, p12, 1e200) ==
        Approx(std::log(6.0) - 7.0 * std::log(1e200)).epsilon(1e-12));
  CHECK(cdf(Distribution::burr12, p12, 1e200) == 1.0);
  // And agree with the naive formula where that one is safe.
  const double z = 0.8;
  const double naive = p3.c * p3.d * std::pow(z, -p3.c - 1.0) *
                       std::pow(1.0 + std::pow(z, -p3.c), -p3.d - 1.0) / p3.scale;
  CHECK(std::exp(logpdf(Distribution::burr3, p3, p3.loc + p3.scale * z)) ==
        Approx(naive).epsilon(1e-13));

  // Outside the support: -inf and 0, not NaN.
  for (const Case& c : kCases) {
    CHECK(logpdf(c.distribution, c.params, c.params.loc) == -kInf);
    CHECK(logpdf(c.distribution, c.params, c.params.loc - 1.0) == -kInf);
    CHECK(cdf(c.distribution, c.params, c.params.loc - 1.0) == 0.0);
  }
}

TEST_CASE("empirical quantile is NumPy's linear (type 7) interpolation", "[calibration]") {
  // Sorted: 1 1 2 3 4 5 6 9, n = 8, h = 7 rho:
  //   rho = 0.5   -> h = 3.5   -> 3 + 0.5   * (4 - 3) = 3.5
  //   rho = 0.3   -> h = 2.1   -> 2 + 0.1   * (3 - 2) = 2.1
  //   rho = 0.1   -> h = 0.7   -> 1 + 0.7   * (1 - 1) = 1
  //   rho = 0.995 -> h = 6.965 -> 6 + 0.965 * (9 - 6) = 8.895   (numpy.quantile agrees)
  const std::vector<double> sample = {3, 1, 4, 1, 5, 9, 2, 6};
  const Result<Fit> empirical = fit(Distribution::empirical, sample);
  REQUIRE(empirical.ok());
  CHECK(empirical->n == 8);
  CHECK_FALSE(empirical->loglik.has_value());
  CHECK_FALSE(empirical->aic.has_value());
  CHECK(*quantile(*empirical, 0.5) == Approx(3.5).epsilon(1e-15));
  CHECK(*quantile(*empirical, 0.3) == Approx(2.1).epsilon(1e-15));
  CHECK(*quantile(*empirical, 0.1) == Approx(1.0).epsilon(1e-15));
  CHECK(*quantile(*empirical, 0.995) == Approx(8.895).epsilon(1e-15));

  const std::vector<double> one = {7.5};
  CHECK(*quantile(*fit(Distribution::empirical, one), 0.995) == 7.5);
}

TEST_CASE("fits recover the generating distribution", "[calibration]") {
  // n = 5000. Tolerances, from the sampling error rather than from the fit:
  //  - ULe: the sample 0.995-quantile has standard error sqrt(rho (1 - rho) / n) / pdf(ULe); the
  //    maximum-likelihood quantile of a correctly specified model is asymptotically at least as
  //    precise, so 3 of those standard errors is a ~3 sigma bound (0.42 -> 1.27 for the paper's
  //    Burr III). Seed 1 lands within 1.3 standard errors for all three families.
  //  - KS distance to the true cdf: the DKW 95 % bound for the empirical cdf,
  //    sqrt(ln(2/0.05) / (2n)) = 0.0192; a fitted model of the right family is closer than the
  //    empirical cdf (seed 1: 0.005-0.007).
  //  - raw parameters loosely: shape, loc and scale trade off along flat ridges. For the paper's
  //    Burr III the profile log-likelihood moves by only ~6 nats as c goes from 8 to 200
  //    (n = 2000), so its raw parameters are not compared at all. Over 20 seeds the relative spread
  //    (sd) of the Burr XII fit is c 3.4 %, d 8.5 %, loc 5.7 %, scale 3.6 %, of the log-normal
  //    s 4.6 %, loc 6.5 %, scale 4.5 %; 25 % is 3 sd of the worst of them.
  constexpr std::size_t n = 5000;
  const double dkw = std::sqrt(std::log(2.0 / 0.05) / (2.0 * n));
  constexpr double rho = 0.995;
  for (const Case& c : kCases) {
    INFO(to_string(c.distribution));
    const std::vector<double> sample = draw(c.distribution, c.params, n, 1);
    const Result<Fit> fitted = fit(c.distribution, sample);
    REQUIRE(fitted.ok());
    CHECK(fitted->n == n);
    CHECK(fitted->params.loc < *std::min_element(sample.begin(), sample.end()));

    const double ule = ppf(c.distribution, c.params, rho);
    const double standard_error =
        std::sqrt(rho * (1.0 - rho) / n) / std::exp(logpdf(c.distribution, c.params, ule));
    CHECK(*quantile(*fitted, rho) == Approx(ule).margin(3.0 * standard_error));
    CHECK(ks_distance(c.distribution, fitted->params, c.params) < dkw);

    for (const std::string_view name : parameter_names(c.distribution)) {
      if (c.distribution == Distribution::burr3) break;
      INFO(name);
      const double truth = *get_parameter(c.params, name);
      CHECK(*get_parameter(fitted->params, name) == Approx(truth).epsilon(0.25));
    }
  }
}

TEST_CASE("the fitted log-likelihood is never below that of the true parameters", "[calibration]") {
  // The maximum over the box is at least the value at any point of it, the truth included; a local
  // optimiser stuck on a ridge or a bad start fails this (typical margin: k/2 ~ 2 nats).
  const Case cases[] = {
      kCases[0],
      kCases[1],
      kCases[2],
      {Distribution::burr3, burr(3.0, 0.5, 0.0, 20.0)},     // heavy tail
      {Distribution::burr12, burr(1.5, 0.5, 5.0, 20.0)},    // tail index c d = 0.75: no mean
      {Distribution::lognorm, lognormal(1.0, 10.0, 15.0)},  // strongly skewed
  };
  for (const Case& c : cases) {
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      const std::vector<double> sample = draw(c.distribution, c.params, 1000, seed);
      const Result<Fit> fitted = fit(c.distribution, sample);
      REQUIRE(fitted.ok());
      INFO(to_string(c.distribution) << " c=" << c.params.c << " seed " << seed);
      CHECK(*fitted->loglik >= log_likelihood(c.distribution, c.params, sample));
      CHECK(*fitted->aic ==
            Approx(2.0 * static_cast<double>(parameter_names(c.distribution).size()) -
                   2.0 * *fitted->loglik));
    }
  }
}

TEST_CASE("an independent local search cannot improve on the fit", "[calibration]") {
  // Nelder-Mead over the raw parameters, started at the fit. A fit stopped short (e.g. BOBYQA cut
  // to 40 evaluations per start) leaves ~0.15 nats here; a converged one leaves ~1e-11. 1e-3 nats
  // allows for the tolerance stop on a flat Burr ridge and is far below the ~2 nats of
  // sampling noise.
  for (const Case& c : kCases) {
    INFO(to_string(c.distribution));
    const std::vector<double> sample = draw(c.distribution, c.params, 1000, 4);
    const Result<Fit> fitted = fit(c.distribution, sample);
    REQUIRE(fitted.ok());
    const std::span<const std::string_view> names = parameter_names(c.distribution);
    const auto params_of = [&](const std::vector<double>& values) {
      Params p;
      for (std::size_t i = 0; i < names.size(); ++i) set_parameter(p, names[i], values[i]);
      return p;
    };
    const auto negative_loglik = [&](const std::vector<double>& values) {
      const Params p = params_of(values);
      return validate(c.distribution, p).empty() ? -log_likelihood(c.distribution, p, sample)
                                                 : kInf;
    };
    std::vector<double> start;
    for (const std::string_view name : names) start.push_back(*get_parameter(fitted->params, name));
    const std::vector<double> audited = nelder_mead(negative_loglik, start, 800);
    CHECK(-negative_loglik(audited) <= *fitted->loglik + 1e-3);
  }
}

TEST_CASE("auto picks the family with the lowest AIC, the generating one on clear-cut samples",
          "[calibration]") {
  // Clear-cut means the families' AICs differ by far more than sampling noise. The margins (AIC of
  // the runner-up minus the winner's, n = 2000) over seeds 1-5: Burr III c = 3, d = 0.5 wins by
  // 7-19; Burr XII c = 10, d = 0.2 by 36-47; log-normal s = 1 by 10-25 for seeds 2-5 (for seed 1 a
  // Burr XII is 4 better: a log-normal lies close to the Burr families, so not every sample tells
  // them apart).
  const struct {
    Case generator;
    std::uint64_t seed;
  } samples[] = {
      {{Distribution::burr3, burr(3.0, 0.5, 0.0, 20.0)}, 1},
      {{Distribution::burr12, burr(10.0, 0.2, 5.0, 20.0)}, 1},
      {{Distribution::lognorm, lognormal(1.0, 10.0, 15.0)}, 2},
  };
  for (const auto& s : samples) {
    INFO(to_string(s.generator.distribution));
    const std::vector<double> sample =
        draw(s.generator.distribution, s.generator.params, 2000, s.seed);
    const Result<Fit> chosen = fit_auto(sample);
    REQUIRE(chosen.ok());
    CHECK(chosen->distribution == s.generator.distribution);
    for (const Distribution family : kParametricFamilies) {
      CHECK(*chosen->aic <= *fit(family, sample)->aic);
    }
  }
}

TEST_CASE("given parameters are scored on a sample", "[calibration]") {
  // Burr III c = 2, d = 3 at x = 1 and 2: pdf = 6 * 2^-4 = 0.375 and 6/8 * 1.25^-4 = 0.3072.
  const std::vector<double> sample = {1.0, 2.0};
  const Result<Fit> scored = evaluate(Distribution::burr3, burr(2.0, 3.0, 0.0, 1.0), sample);
  REQUIRE(scored.ok());
  CHECK(*scored->loglik == Approx(std::log(0.375) + std::log(0.3072)).epsilon(1e-14));
  CHECK(*scored->aic == Approx(8.0 - 2.0 * *scored->loglik).epsilon(1e-14));
  CHECK(scored->n == 2);

  // Fields of other families are not carried along.
  Params with_stray_s = burr(2.0, 3.0, 0.0, 1.0);
  with_stray_s.s = 0.5;
  CHECK(std::isnan(evaluate(Distribution::burr3, with_stray_s, sample)->params.s));

  // A point at or below loc has zero likelihood: reported as such, not as an error or NaN.
  const Result<Fit> outside = evaluate(Distribution::lognorm, lognormal(0.3, 1.5, 1.0), sample);
  REQUIRE(outside.ok());
  CHECK(*outside->loglik == -kInf);
  CHECK(*outside->aic == kInf);
}

TEST_CASE("fits are deterministic", "[calibration]") {
  const std::vector<double> sample = draw(Distribution::burr3, kPaperBurr3, 500, 7);
  const Result<Fit> first = fit(Distribution::burr3, sample);
  const Result<Fit> second = fit(Distribution::burr3, sample);
  REQUIRE(first.ok());
  REQUIRE(second.ok());
  CHECK(first->params.c == second->params.c);
  CHECK(first->params.d == second->params.d);
  CHECK(first->params.loc == second->params.loc);
  CHECK(first->params.scale == second->params.scale);
  CHECK(*first->loglik == *second->loglik);
}

TEST_CASE("names and parameter lists for printing and parsing", "[calibration]") {
  for (const Distribution d : {Distribution::burr3, Distribution::burr12, Distribution::lognorm,
                               Distribution::empirical}) {
    CHECK(parse_distribution(to_string(d)) == d);
  }
  CHECK_FALSE(parse_distribution("weibull").has_value());
  CHECK_FALSE(
      parse_distribution("auto").has_value());  // a choice of the caller, not a distribution

  const std::vector<std::string_view> burr_names(parameter_names(Distribution::burr3).begin(),
                                                 parameter_names(Distribution::burr3).end());
  CHECK(burr_names == std::vector<std::string_view>{"c", "d", "loc", "scale"});
  const std::vector<std::string_view> lognormal_names(
      parameter_names(Distribution::lognorm).begin(), parameter_names(Distribution::lognorm).end());
  CHECK(lognormal_names == std::vector<std::string_view>{"s", "loc", "scale"});
  CHECK(parameter_names(Distribution::empirical).empty());

  Params p;
  CHECK(set_parameter(p, "scale", 2.5));
  CHECK(get_parameter(p, "scale") == 2.5);
  CHECK_FALSE(set_parameter(p, "sigma", 1.0));
  CHECK_FALSE(get_parameter(p, "sigma").has_value());
}

TEST_CASE("bad input is an error with a message, never NaN", "[calibration]") {
  const std::vector<double> empty;
  const std::vector<double> with_nan = {1.0, kNaN, 2.0};
  const std::vector<double> with_inf = {1.0, kInf};
  const std::vector<double> constant = {3.0, 3.0, 3.0, 3.0, 3.0, 3.0};
  const std::vector<double> too_short = {1.0, 2.0, 3.0, 4.0};

  CHECK(fit(Distribution::burr3, empty).error() == "sample is empty");
  CHECK(fit(Distribution::empirical, empty).error() == "sample is empty");
  CHECK(fit_auto(empty).error() == "sample is empty");
  CHECK(fit(Distribution::lognorm, with_nan).error() == "sample[1] is not finite (got nan)");
  CHECK(fit(Distribution::empirical, with_inf).error() == "sample[1] is not finite (got inf)");
  CHECK(fit(Distribution::burr12, constant).error() == "sample has no spread: every value is 3");
  CHECK(fit(Distribution::burr3, too_short).error() ==
        "a burr3 fit needs more than 4 points (got 4)");
  CHECK(fit(Distribution::lognorm, too_short).ok());
  CHECK(evaluate(Distribution::burr3, kPaperBurr3, empty).error() == "sample is empty");

  CHECK(validate(Distribution::burr3, kPaperBurr3).empty());
  CHECK(validate(Distribution::burr3, burr(16.9, 1.1, 0.0, -1.0)) == "scale must be > 0 (got -1)");
  CHECK(validate(Distribution::burr12, burr(0.0, 1.1, 0.0, 1.0)) == "c must be > 0 (got 0)");
  CHECK(validate(Distribution::burr3, burr(1.0, -2.5, 0.0, 1.0)) == "d must be > 0 (got -2.5)");
  CHECK(validate(Distribution::lognorm, lognormal(0.5, kInf, 1.0)) ==
        "loc must be finite (got inf)");
  CHECK(validate(Distribution::lognorm, burr(1.0, 1.0, 0.0, 1.0)) == "s is missing or NaN");
  CHECK(validate(Distribution::empirical, Params{}).empty());

  CHECK(evaluate(Distribution::burr3, burr(16.9, 1.1, 0.0, 0.0), too_short).error() ==
        "scale must be > 0 (got 0)");
  CHECK(quantile(Distribution::burr3, burr(16.9, 1.1, 0.0, 0.0), 0.995).error() ==
        "scale must be > 0 (got 0)");
  for (const double rho : {0.0, 1.0, -0.5, 1.5, kNaN}) {
    const Result<double> ule = quantile(Distribution::burr3, kPaperBurr3, rho);
    REQUIRE_FALSE(ule.ok());
    CHECK(ule.error().rfind("rho must be in (0, 1) (got ", 0) == 0);
    CHECK_FALSE(quantile(*fit(Distribution::empirical, too_short), rho).ok());
  }
  CHECK_FALSE(quantile(Distribution::empirical, Params{}, 0.5).ok());
}

TEST_CASE("a large sample is fitted on levels and lands where a search of the whole would", "[calibration]") {
  // n = 100,000: searched on 16,384 order statistics, refined on 65,536, then on the whole. An
  // independent local search on the whole sample, started at the fit, gains at most 0.01 nats
  // (a refinement stopped on the coarse objective's tolerance left ~0.075 here); the fit also
  // beats the truth and its ULe is within its sampling error of the truth's.
  constexpr std::size_t n = 100'000;
  const Case c = kCases[0];
  const std::vector<double> sample = draw(c.distribution, c.params, n, 11);
  std::vector<double> reported;
  const Result<Fit> fitted = fit(c.distribution, sample, [&](double done) { reported.push_back(done); });
  REQUIRE(fitted.ok());
  CHECK(*fitted->loglik >= log_likelihood(c.distribution, c.params, sample));
  const double ule = ppf(c.distribution, c.params, 0.995);
  const double standard_error = std::sqrt(0.995 * 0.005 / n) / std::exp(logpdf(c.distribution, c.params, ule));
  CHECK(*quantile(*fitted, 0.995) == Approx(ule).margin(3.0 * standard_error));

  const auto negative_loglik = [&](const std::vector<double>& v) {
    const Params p = burr(v[0], v[1], v[2], v[3]);
    return validate(c.distribution, p).empty() ? -log_likelihood(c.distribution, p, sample) : kInf;
  };
  const Params& f = fitted->params;
  const std::vector<double> audited = nelder_mead(negative_loglik, {f.c, f.d, f.loc, f.scale}, 300);
  CHECK(-negative_loglik(audited) <= *fitted->loglik + 0.01);

  // Progress: reported, never backwards, within [0, 1].
  REQUIRE(reported.size() > 100);
  CHECK(std::is_sorted(reported.begin(), reported.end()));
  CHECK(reported.front() >= 0.0);
  CHECK(reported.back() <= 1.0);
}

// ---- block maxima (issue 28): a Gumbel fit to per-drive maxima, and the level for a rate ----

TEST_CASE("gumbel: the fit recovers the parameters of a large sample drawn from it") {
  const erm::calibration::Gumbel truth{10.0, 2.0};
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> u(1e-12, 1.0 - 1e-12);
  std::vector<double> x(20000);
  for (double& v : x) v = truth.quantile(u(rng));
  const auto fit = erm::calibration::fit_gumbel(x);
  REQUIRE(fit.ok());
  REQUIRE(fit->location == Approx(10.0).margin(0.05));
  REQUIRE(fit->scale == Approx(2.0).margin(0.04));
}

TEST_CASE("gumbel: the fit is the likelihood's stationary point (finite differences)") {
  const std::vector<double> x{3.1, 4.7, 2.2, 5.9, 3.3, 8.0, 4.1, 3.9, 6.5, 2.8, 4.4};
  const auto fit = erm::calibration::fit_gumbel(x);
  REQUIRE(fit.ok());
  auto loglik = [&](double mu, double beta) {
    double l = 0.0;
    for (double v : x) {
      const double z = (v - mu) / beta;
      l += -std::log(beta) - z - std::exp(-z);
    }
    return l;
  };
  const double h = 1e-5, mu = fit->location, beta = fit->scale;
  REQUIRE((loglik(mu + h, beta) - loglik(mu - h, beta)) / (2 * h) == Approx(0.0).margin(1e-6));
  REQUIRE((loglik(mu, beta + h) - loglik(mu, beta - h)) / (2 * h) == Approx(0.0).margin(1e-6));
  // And a maximum: every neighbour is lower.
  for (const double dm : {-0.1, 0.1})
    for (const double db : {-0.1, 0.1}) REQUIRE(loglik(mu + dm, beta + db) < loglik(mu, beta));
}

TEST_CASE("gumbel: the level for a rate is exceeded by a block's maximum with rate x block length") {
  const erm::calibration::Gumbel g{5.0, 1.5};
  // 1 an hour, blocks of 12 s: p = 1/300.
  const auto level = erm::calibration::level_for_rate(g, 1.0, 12.0 / 3600.0);
  REQUIRE(level.ok());
  REQUIRE(1.0 - g.cdf(level.value()) == Approx(1.0 / 300.0).epsilon(1e-9));
  // By hand: mu - beta ln(-ln(1 - p)).
  REQUIRE(level.value() == Approx(5.0 - 1.5 * std::log(-std::log(1.0 - 1.0 / 300.0))).epsilon(1e-12));
  // Capped at p = 0.5: the median.
  REQUIRE(erm::calibration::level_for_rate(g, 1e6, 1.0).value() == Approx(g.quantile(0.5)));
}

TEST_CASE("gumbel: bad samples and rates are refused with a message") {
  REQUIRE_FALSE(erm::calibration::fit_gumbel(std::vector<double>{1.0, 2.0}).ok());
  REQUIRE_FALSE(erm::calibration::fit_gumbel(std::vector<double>{3.0, 3.0, 3.0}).ok());
  REQUIRE(erm::calibration::fit_gumbel(std::vector<double>{1.0, std::nan(""), 2.0, 3.0}).error() == "a maximum is not finite");
  REQUIRE_FALSE(erm::calibration::level_for_rate({0.0, 1.0}, 0.0, 1.0).ok());
  REQUIRE_FALSE(erm::calibration::level_for_rate({0.0, 1.0}, 1.0, -1.0).ok());
}
