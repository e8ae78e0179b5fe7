// The tick-path GP and its offline MAP fit, checked against a dense double-precision reference
// written here from the textbook formulas (Rasmussen & Williams 2006, eqs. 2.25-2.26 and 5.8-5.9):
// its own kernel code, the full kernel matrix and an Eigen LLT solve. Nothing here reuses the
// implementation's kernels, factor or substitutions.
//
// Tolerance of the reference comparisons: 1e-10 absolute. The matrices compared are
// A = K + sn2 I with sf2 = sn2 = 0.01, so cond(A) <= 1 + n sf2 / sn2 = 31 (n <= 30). Backward-
// stable Cholesky solves then agree to about cond(A) * n * eps * |y| ~ 31 * 30 * 2e-16 * 25 ~ 5e-12
// on targets of the responder's size (|y| up to ~25 with the age penalty), and the variance
// (scale sf2 = 0.01) far better. 1e-10 keeps a 20x margin over that and is still ~1e7 times
// smaller than any formula error could hide behind (a wrong kernel term or a missing factor
// moves results by >= 1e-4 on these scales). The one exception, tiny configured noise, where
// the data themselves are ill-posed in double, is argued at its test.

#include <catch2/catch.hpp>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "algorithms/gp/gaussian_process.hpp"
#include "algorithms/gp/gp_hyperparameters.hpp"
#include "algorithms/gp/gp_tick_fit.hpp"
#include "tests/support/alloc_counter.hpp"

using erm::base::Status;
using erm::gp::FitOptions;
using erm::gp::GpConfig;
using erm::gp::KernelKind;
using erm::gp::MeanKind;

namespace {

using Gp = erm::gp::GaussianProcess<30, 2>;
using Point = Gp::Point;
using Config = Gp::Config;

constexpr std::array<KernelKind, 3> all_kernels = {KernelKind::matern52, KernelKind::matern32,
                                                   KernelKind::squared_exponential};
constexpr double reference_tolerance = 1e-10;  // see the top of this file

struct DataSet {
  std::vector<Point> x;
  std::vector<double> y;
};

// ---- The dense reference -----------------------------------------------------------------

// Written for a scalar type S: double for the main comparisons, long double where the data
// are so ill-conditioned that the reference's own rounding would dominate.
template <class S>
using Vec2 = Eigen::Matrix<S, 2, 1>;
template <class S>
using VecX = Eigen::Matrix<S, Eigen::Dynamic, 1>;
template <class S>
using MatX = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;

template <class S>
Vec2<S> vec(const Point& p) {
  return {static_cast<S>(p[0]), static_cast<S>(p[1])};
}

template <class S>
Vec2<S> length_scales(const Config& c) {
  return vec<S>(c.kernel.length_scales);
}

template <class S>
S scaled_distance(const Config& c, const Point& a, const Point& b) {
  return ((vec<S>(a) - vec<S>(b)).array() / length_scales<S>(c).array()).matrix().norm();
}

// The textbook kernels in r (Rasmussen & Williams eqs. 4.9, 4.17).
template <class S>
S reference_kernel(const Config& c, const Point& a, const Point& b) {
  using std::exp, std::sqrt;
  const S r = scaled_distance<S>(c, a, b);
  const S sf2 = c.kernel.signal_variance;
  const S s5 = sqrt(S(5)), s3 = sqrt(S(3));
  switch (c.kernel.kind) {
    case KernelKind::matern52: return sf2 * (1 + s5 * r + 5 * r * r / 3) * exp(-s5 * r);
    case KernelKind::matern32: return sf2 * (1 + s3 * r) * exp(-s3 * r);
    case KernelKind::squared_exponential: return sf2 * exp(-r * r / 2);
  }
  return 0;
}

// Chain rule, dk/dr * dr/da with dr/da = (a - b) / (l^2 r), dk/dr by the product rule on the
// forms above (unsimplified). At r = 0 the gradient is zero: dk/dr vanishes like r.
template <class S>
Vec2<S> reference_kernel_gradient(const Config& c, const Point& a, const Point& b) {
  using std::exp, std::sqrt;
  const S r = scaled_distance<S>(c, a, b);
  if (r == 0) return Vec2<S>::Zero();
  const S sf2 = c.kernel.signal_variance;
  const S s5 = sqrt(S(5)), s3 = sqrt(S(3));
  S dk_dr = 0;
  switch (c.kernel.kind) {
    case KernelKind::matern52:
      dk_dr = sf2 *
              ((s5 + 10 * r / 3) * exp(-s5 * r) - s5 * (1 + s5 * r + 5 * r * r / 3) * exp(-s5 * r));
      break;
    case KernelKind::matern32:
      dk_dr = sf2 * (s3 * exp(-s3 * r) - s3 * (1 + s3 * r) * exp(-s3 * r));
      break;
    case KernelKind::squared_exponential: dk_dr = -sf2 * r * exp(-r * r / 2); break;
  }
  const Vec2<S> l = length_scales<S>(c);
  return dk_dr * ((vec<S>(a) - vec<S>(b)).array() / (l.array() * l.array() * r)).matrix();
}

// The textbook posterior: mu = m + k*^T A^-1 (y - m), s2 = k** - k*^T A^-1 k*,
// A = K + diag(sn2 + jitter); gradients by differentiating k* only.
template <class S>
struct ReferencePosterior {
  Config config;
  std::vector<Point> x;
  Eigen::LLT<MatX<S>> llt;
  VecX<S> alpha;

  ReferencePosterior(const Config& c, const DataSet& data, const std::vector<double>& jitter)
      : config(c), x(data.x) {
    const auto n = static_cast<Eigen::Index>(x.size());
    MatX<S> a(n, n);
    for (Eigen::Index i = 0; i < n; ++i) {
      for (Eigen::Index j = 0; j < n; ++j) a(i, j) = reference_kernel<S>(c, x[idx(i)], x[idx(j)]);
      a(i, i) += S(c.noise_variance) + S(jitter[idx(i)]);
    }
    llt.compute(a);
    REQUIRE(llt.info() == Eigen::Success);
    VecX<S> r(n);
    for (Eigen::Index i = 0; i < n; ++i) r(i) = S(data.y[idx(i)]) - S(c.prior_mean);
    alpha = llt.solve(r);
  }

  static std::size_t idx(Eigen::Index i) { return static_cast<std::size_t>(i); }

  Gp::Prediction at(const Point& q) const {
    const auto n = static_cast<Eigen::Index>(x.size());
    VecX<S> k(n);
    MatX<S> dk(n, 2);
    for (Eigen::Index j = 0; j < n; ++j) {
      k(j) = reference_kernel<S>(config, q, x[idx(j)]);
      dk.row(j) = reference_kernel_gradient<S>(config, q, x[idx(j)]).transpose();
    }
    const VecX<S> a_inv_k = llt.solve(k);
    const Vec2<S> mean_gradient = dk.transpose() * alpha;
    const Vec2<S> variance_gradient = -2 * dk.transpose() * a_inv_k;
    Gp::Prediction p;
    p.mean = static_cast<double>(S(config.prior_mean) + k.dot(alpha));
    p.variance = static_cast<double>(reference_kernel<S>(config, q, q) - k.dot(a_inv_k));
    p.mean_gradient = {static_cast<double>(mean_gradient(0)),
                       static_cast<double>(mean_gradient(1))};
    p.variance_gradient = {static_cast<double>(variance_gradient(0)),
                           static_cast<double>(variance_gradient(1))};
    return p;
  }
};

// ---- Data and helpers --------------------------------------------------------------------

// n points in [0,1]^2 and targets shaped like the responder's: a small error-rate plus the age
// penalty q(tau) = 6.15 ln(tau) + 0.1 (METHOD.md section 5), up to ~21.
DataSet responder_data(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> rate(0.0, 0.3);
  DataSet data;
  for (std::size_t i = 0; i < n; ++i) {
    data.x.push_back({unit(rng), unit(rng)});
    data.y.push_back(rate(rng) + 6.15 * std::log(static_cast<double>(n - i)) + 0.1);
  }
  return data;
}

// Replaces every other point by a copy of its predecessor, displaced by `offset` (0: exact).
DataSet with_duplicates(DataSet data, double offset) {
  for (std::size_t i = 1; i < data.x.size(); i += 2) {
    data.x[i] = {data.x[i - 1][0] + offset, data.x[i - 1][1] - offset};
  }
  return data;
}

Config config_for(KernelKind kind, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> length(0.1, 1.0);
  Config c;
  c.kernel.kind = kind;
  c.kernel.length_scales = {length(rng), length(rng)};
  c.prior_mean = (seed % 2 == 0) ? 0.0 : 3.0;
  return c;
}

// Builds a GP from a data set; every add must succeed (ok or jittered).
Gp build(const Config& c, const DataSet& data) {
  Gp gp;
  REQUIRE(gp.configure(c) == Status::ok);
  for (std::size_t i = 0; i < data.x.size(); ++i)
    REQUIRE(usable(gp.add_point(data.x[i], data.y[i])));
  return gp;
}

std::vector<double> jitters(const Gp& gp) {
  std::vector<double> j;
  for (std::size_t i = 0; i < gp.size(); ++i) j.push_back(gp.jitter(i));
  return j;
}

// Query points: random ones and the training inputs themselves (r = 0 for one kernel term).
std::vector<Point> queries(const DataSet& data, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(-0.1, 1.1);
  std::vector<Point> q(data.x);
  for (int i = 0; i < 8; ++i) q.push_back({unit(rng), unit(rng)});
  return q;
}

Gp::Prediction predicted(const Gp& gp, const Point& x) {
  const auto r = gp.predict(x);
  REQUIRE(r.status() == Status::ok);
  return r.value();
}

// Largest absolute difference over all four outputs.
double max_difference(const Gp::Prediction& a, const Gp::Prediction& b) {
  double m = std::max(std::abs(a.mean - b.mean), std::abs(a.variance - b.variance));
  for (std::size_t d = 0; d < 2; ++d) {
    m = std::max(m, std::abs(a.mean_gradient[d] - b.mean_gradient[d]));
    m = std::max(m, std::abs(a.variance_gradient[d] - b.variance_gradient[d]));
  }
  return m;
}

// Largest difference between two GPs at q, over predict and predict_mean.
double posterior_difference(const Gp& a, const Gp& b, const Point& q) {
  const Gp::Mean ma = a.predict_mean(q).value();
  const Gp::Mean mb = b.predict_mean(q).value();
  return std::max({max_difference(predicted(a, q), predicted(b, q)), std::abs(ma.mean - mb.mean),
                   std::abs(ma.gradient[0] - mb.gradient[0]),
                   std::abs(ma.gradient[1] - mb.gradient[1])});
}

// Worst absolute differences between the GP and the reference over a data set's queries, and
// max(1, largest reference magnitude) of the mean and of its gradient, for relative bounds.
struct Differences {
  double mean = 0.0, mean_gradient = 0.0, variance = 0.0, variance_gradient = 0.0;
  double mean_only = 0.0, mean_only_gradient = 0.0;  // predict_mean, the O(n) path
  double mean_scale = 1.0, mean_gradient_scale = 1.0;

  double all() const {
    return std::max(
        {mean, mean_gradient, variance, variance_gradient, mean_only, mean_only_gradient});
  }
};

template <class S>
Differences compare_posteriors(const Gp& gp, const ReferencePosterior<S>& reference,
                               const std::vector<Point>& at) {
  Differences worst;
  for (const Point& q : at) {
    const Gp::Prediction p = predicted(gp, q);
    REQUIRE(std::isfinite(p.mean));
    REQUIRE(p.variance >= 0.0);
    const Gp::Prediction e = reference.at(q);
    const auto mean_only = gp.predict_mean(q);
    REQUIRE(mean_only.status() == Status::ok);
    const Gp::Mean m = mean_only.value();
    worst.mean = std::max(worst.mean, std::abs(p.mean - e.mean));
    worst.mean_only = std::max(worst.mean_only, std::abs(m.mean - e.mean));
    worst.variance = std::max(worst.variance, std::abs(p.variance - std::max(e.variance, 0.0)));
    worst.mean_scale = std::max(worst.mean_scale, std::abs(e.mean));
    for (std::size_t d = 0; d < 2; ++d) {
      REQUIRE(std::isfinite(p.mean_gradient[d]));
      REQUIRE(std::isfinite(p.variance_gradient[d]));
      worst.mean_gradient =
          std::max(worst.mean_gradient, std::abs(p.mean_gradient[d] - e.mean_gradient[d]));
      worst.variance_gradient = std::max(worst.variance_gradient,
                                         std::abs(p.variance_gradient[d] - e.variance_gradient[d]));
      worst.mean_only_gradient =
          std::max(worst.mean_only_gradient, std::abs(m.gradient[d] - e.mean_gradient[d]));
      worst.mean_gradient_scale = std::max(worst.mean_gradient_scale, std::abs(e.mean_gradient[d]));
    }
  }
  return worst;
}

template <class S = double>
Differences compare_with_reference(const Config& c, const DataSet& data, std::uint64_t seed) {
  const Gp gp = build(c, data);
  const ReferencePosterior<S> reference(c, data, jitters(gp));
  return compare_posteriors(gp, reference, queries(data, seed));
}

// Adds the data: every point must be usable, at least one jittered, and each status must agree
// with its recorded jitter, which is at most the floor (from a squared pivot >= 0 in exact
// arithmetic; the factor 2 allows a pivot that rounding took slightly below zero).
void require_jittered_build(const Config& c, const DataSet& data) {
  Gp gp;
  REQUIRE(gp.configure(c) == Status::ok);
  bool any_jittered = false;
  for (std::size_t i = 0; i < data.x.size(); ++i) {
    const Status s = gp.add_point(data.x[i], data.y[i]);
    REQUIRE(usable(s));
    REQUIRE((s == Status::jittered) == (gp.jitter(i) > 0.0));
    REQUIRE(gp.jitter(i) <= 2.0 * gp.min_pivot());
    any_jittered = any_jittered || s == Status::jittered;
  }
  REQUIRE(any_jittered);
}

}  // namespace

// ---- Kernels -----------------------------------------------------------------------------

TEST_CASE("kernels match the textbook forms, with finite zero gradients at r = 0") {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (const KernelKind kind : all_kernels) {
    CAPTURE(erm::gp::to_string(kind));
    const Config c = config_for(kind, 5);
    for (int trial = 0; trial < 50; ++trial) {
      const Point a{unit(rng), unit(rng)};
      const Point b{unit(rng), unit(rng)};
      REQUIRE(std::abs(erm::gp::kernel(c.kernel, a, b) - reference_kernel<double>(c, a, b)) <
              1e-16);
      const auto g = erm::gp::kernel_gradient(c.kernel, a, b);
      const Eigen::Vector2d expected = reference_kernel_gradient<double>(c, a, b);
      REQUIRE(std::abs(g[0] - expected(0)) < 1e-15);
      REQUIRE(std::abs(g[1] - expected(1)) < 1e-15);
    }
    const Point a{0.25, 0.75};
    REQUIRE(erm::gp::kernel(c.kernel, a, a) == c.kernel.signal_variance);
    const auto g = erm::gp::kernel_gradient(c.kernel, a, a);
    REQUIRE(g[0] == 0.0);
    REQUIRE(g[1] == 0.0);
    // Finite but astronomically far apart: exactly zero, not inf * 0.
    const Point far{1e200, -1e200};
    REQUIRE(erm::gp::kernel(c.kernel, a, far) == 0.0);
  }
}

// ---- Posterior against the reference -----------------------------------------------------

TEST_CASE("posterior mean, variance and gradients match the dense reference, n = 1..30") {
  for (const KernelKind kind : all_kernels) {
    CAPTURE(erm::gp::to_string(kind));
    for (std::size_t n = 1; n <= Gp::capacity; ++n) {
      CAPTURE(n);
      const Config c = config_for(kind, n);
      const DataSet data = responder_data(n, 100 + n);
      const Gp gp = build(c, data);
      for (std::size_t i = 0; i < n; ++i) REQUIRE(gp.jitter(i) == 0.0);
      REQUIRE(compare_with_reference(c, data, 200 + n).all() < reference_tolerance);
    }
  }
}

TEST_CASE("near-duplicate and duplicate inputs with the default noise need no jitter") {
  for (const KernelKind kind : all_kernels) {
    for (const double offset : {1e-9, 0.0}) {
      CAPTURE(erm::gp::to_string(kind), offset);
      for (std::size_t n = 2; n <= Gp::capacity; n += 7) {
        const Config c = config_for(kind, n);
        const DataSet data = with_duplicates(responder_data(n, 300 + n), offset);
        Gp gp;
        REQUIRE(gp.configure(c) == Status::ok);
        for (std::size_t i = 0; i < n; ++i)
          REQUIRE(gp.add_point(data.x[i], data.y[i]) == Status::ok);
        REQUIRE(compare_with_reference(c, data, 400 + n).all() < reference_tolerance);
      }
    }
  }
}

// With sn2 = 1e-14 next to sf2 = 0.01, duplicates drive a pivot to ~0 and the policy jitters.
// Such data are ill-posed in double itself: a point's own noise enters the factor only as
// (sf2 + sn2) - sf2, known to eps (sf2 + sn2) / sn2 ~ 2e-4 relative, and with conflicting
// targets at a duplicate the mean is a noise-weighted average of them (the squared-exponential
// kernel is, besides, near-singular at such noise even without duplicates). So the mean and its
// gradient are compared relative to their size with that bound, against a long-double reference
// so that the reference's own rounding is no part of it; the variance, which does not see the
// targets, still to 1e-10. (Measured: relative mean errors <= 2e-5 on both mean paths,
// variance errors <= 1e-13.)
TEST_CASE("duplicates with tiny noise are jittered; the reference with that jitter agrees") {
  struct Variant {
    double offset;
    bool repeated_targets;  // the duplicate also repeats its predecessor's target
  };
  for (const KernelKind kind : all_kernels) {
    for (const Variant v : {Variant{0.0, false}, Variant{1e-9, false}, Variant{0.0, true}}) {
      CAPTURE(erm::gp::to_string(kind), v.offset, v.repeated_targets);
      for (std::size_t n = 2; n <= Gp::capacity; n += 4) {
        CAPTURE(n);
        Config c = config_for(kind, n);
        c.noise_variance = 1e-14;
        DataSet data = with_duplicates(responder_data(n, 500 + n), v.offset);
        for (std::size_t i = 1; v.repeated_targets && i < n; i += 2) data.y[i] = data.y[i - 1];
        require_jittered_build(c, data);
        const Differences d = compare_with_reference<long double>(c, data, 600 + n);
        const double bound = std::numeric_limits<double>::epsilon() *
                             (c.kernel.signal_variance + c.noise_variance) / c.noise_variance;
        REQUIRE(d.mean < bound * d.mean_scale);
        REQUIRE(d.mean_gradient < bound * d.mean_gradient_scale);
        REQUIRE(d.variance < reference_tolerance);
        REQUIRE(d.variance_gradient < reference_tolerance);
        REQUIRE(d.mean_only < bound * d.mean_scale);
        REQUIRE(d.mean_only_gradient < bound * d.mean_gradient_scale);
      }
    }
  }
}

TEST_CASE("gradients match central finite differences of the GP's own mean and variance") {
  // Central differences with h = 1e-6: truncation h^2/6 |f'''| and rounding eps |f| / h, both
  // below ~1e-8 for |y| ~ 20 and length-scales >= 0.1; Matérn 3/2 is only C^2 at the training
  // inputs, which bounds f''' one-sidedly and keeps the same order.
  const double h = 1e-6;
  for (const KernelKind kind : all_kernels) {
    CAPTURE(erm::gp::to_string(kind));
    double worst = 0.0;
    for (std::size_t n : {1, 5, 17, 30}) {
      const Config c = config_for(kind, n);
      const DataSet data = responder_data(n, 900 + n);
      const Gp gp = build(c, data);
      for (const Point& q : queries(data, 1000 + n)) {
        const Gp::Prediction p = predicted(gp, q);
        for (std::size_t d = 0; d < 2; ++d) {
          Point up = q;
          Point down = q;
          up[d] += h;
          down[d] -= h;
          const Gp::Prediction pu = predicted(gp, up);
          const Gp::Prediction pd = predicted(gp, down);
          worst = std::max(worst, std::abs((pu.mean - pd.mean) / (2 * h) - p.mean_gradient[d]));
          worst = std::max(
              worst, std::abs((pu.variance - pd.variance) / (2 * h) - p.variance_gradient[d]));
        }
      }
    }
    REQUIRE(worst < 1e-7);
  }
}

TEST_CASE("an empty GP predicts the prior") {
  Gp gp;
  Config c;
  c.prior_mean = 2.0;
  REQUIRE(gp.configure(c) == Status::ok);
  const Gp::Prediction p = predicted(gp, {0.3, 0.4});
  REQUIRE(p.mean == 2.0);
  REQUIRE(p.variance == c.kernel.signal_variance);
  REQUIRE(p.mean_gradient == Point{0.0, 0.0});
  REQUIRE(p.variance_gradient == Point{0.0, 0.0});
  REQUIRE(gp.predict_mean({0.3, 0.4}).value().mean == 2.0);
  REQUIRE(gp.log_marginal_likelihood() == 0.0);
}

// ---- Re-targeting, batches, reconfiguration ----------------------------------------------

TEST_CASE("set_targets and set_target equal a fresh GP built with the new targets") {
  // Same factor, same substitution code: agreement to rounding of the re-solve (1e-13).
  for (const KernelKind kind : all_kernels) {
    const Config c = config_for(kind, 3);
    const DataSet data = responder_data(30, 1100);
    DataSet retargeted = responder_data(30, 1101);
    retargeted.x = data.x;

    Gp gp = build(c, data);
    REQUIRE(gp.set_targets(retargeted.y) == Status::ok);
    const Gp fresh = build(c, retargeted);
    for (const Point& q : queries(data, 1102)) {
      REQUIRE(posterior_difference(gp, fresh, q) < 1e-13);
    }
    REQUIRE(std::abs(gp.log_marginal_likelihood() - fresh.log_marginal_likelihood()) < 1e-10);

    retargeted.y[7] = -4.0;
    REQUIRE(gp.set_target(7, -4.0) == Status::ok);
    const Gp fresh_one = build(c, retargeted);
    for (const Point& q : queries(data, 1103)) {
      REQUIRE(posterior_difference(gp, fresh_one, q) < 1e-13);
    }
  }
}

TEST_CASE("batched predictions equal the single-point calls; both mean paths agree") {
  std::mt19937_64 rng(1200);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Point> candidates(2 * Gp::batch_chunk + 17);  // two full chunks and a partial one
  for (Point& p : candidates) p = {unit(rng), unit(rng)};
  std::vector<double> mean(candidates.size());
  std::vector<double> variance(candidates.size());
  std::vector<double> mean_only(candidates.size());
  for (const KernelKind kind : all_kernels) {
    for (std::size_t n : {0, 1, 13, 29, 30}) {
      CAPTURE(erm::gp::to_string(kind), n);
      const Config c = config_for(kind, n);
      Gp gp = build(c, responder_data(n, 1300 + n));
      REQUIRE(gp.predict_batch(candidates, mean, variance) == Status::ok);
      REQUIRE(gp.predict_mean_batch(candidates, mean_only) == Status::ok);
      for (std::size_t i = 0; i < candidates.size(); ++i) {
        const Gp::Prediction p = predicted(gp, candidates[i]);
        const Gp::Mean m = gp.predict_mean(candidates[i]).value();
        REQUIRE(std::abs(mean[i] - p.mean) < 1e-13);
        REQUIRE(std::abs(variance[i] - p.variance) < 1e-15);
        REQUIRE(std::abs(mean_only[i] - m.mean) < 1e-13);
        // The O(n) path (k^T alpha) against the O(n^2) one ((L^-1 k)^T z): rounding only.
        REQUIRE(std::abs(m.mean - p.mean) < 1e-12);
        REQUIRE(std::abs(m.gradient[0] - p.mean_gradient[0]) < 1e-11);
        REQUIRE(std::abs(m.gradient[1] - p.mean_gradient[1]) < 1e-11);
      }
    }
  }
}

TEST_CASE("batch predictions reject mismatched spans and non-finite candidates without writing") {
  Gp gp = build(Config{}, responder_data(5, 1400));
  std::vector<Point> candidates(3, Point{0.5, 0.5});
  std::vector<double> mean(3, -1.0);
  std::vector<double> variance(2, -1.0);
  REQUIRE(gp.predict_batch(candidates, mean, variance) == Status::size_mismatch);
  variance.resize(3, -1.0);
  candidates[2][1] = std::numeric_limits<double>::quiet_NaN();
  REQUIRE(gp.predict_batch(candidates, mean, variance) == Status::not_finite);
  REQUIRE(gp.predict_mean_batch(candidates, mean) == Status::not_finite);
  REQUIRE(mean == std::vector<double>(3, -1.0));
  REQUIRE(variance == std::vector<double>(3, -1.0));
  variance.pop_back();
  REQUIRE(gp.predict_mean_batch(candidates, variance) == Status::size_mismatch);
  REQUIRE(gp.predict_batch({}, {}, {}) == Status::ok);
  REQUIRE(gp.predict_mean_batch({}, {}) == Status::ok);
  const Point infinite{0.1, std::numeric_limits<double>::infinity()};
  REQUIRE(gp.predict(infinite).status() == Status::not_finite);
  REQUIRE(gp.predict_mean(infinite).status() == Status::not_finite);
}

TEST_CASE("configure refactors held points: equal to a GP built under the new configuration") {
  const DataSet data = responder_data(30, 1500);
  Gp gp = build(Config{}, data);
  Config c = config_for(KernelKind::matern32, 1501);
  c.kernel.signal_variance = 0.05;
  c.noise_variance = 0.02;
  REQUIRE(gp.configure(c) == Status::ok);
  const Gp fresh = build(c, data);
  for (const Point& q : queries(data, 1502)) {
    REQUIRE(posterior_difference(gp, fresh, q) < 1e-13);
  }
}

// ---- Failure modes -----------------------------------------------------------------------

TEST_CASE("the 31st point is refused with capacity_exceeded") {
  Gp gp = build(Config{}, responder_data(30, 1600));
  REQUIRE(gp.full());
  const Gp::Prediction before = predicted(gp, {0.4, 0.6});
  REQUIRE(gp.add_point({0.5, 0.5}, 1.0) == Status::capacity_exceeded);
  REQUIRE(gp.size() == 30);
  REQUIRE(max_difference(predicted(gp, {0.4, 0.6}), before) == 0.0);
  gp.clear();
  REQUIRE(gp.empty());
  REQUIRE(gp.add_point({0.5, 0.5}, 1.0) == Status::ok);
}

TEST_CASE("non-finite inputs are refused with not_finite and leave the state unchanged") {
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  constexpr double inf = std::numeric_limits<double>::infinity();
  const DataSet data = responder_data(12, 1700);
  Gp gp = build(Config{}, data);
  const auto probe = [&] {
    std::vector<double> v{static_cast<double>(gp.size()), gp.log_marginal_likelihood()};
    for (std::size_t i = 0; i < gp.size(); ++i) {
      v.insert(v.end(), {gp.point(i)[0], gp.point(i)[1], gp.target(i), gp.jitter(i)});
    }
    for (const Point& q : queries(data, 1701)) {
      const Gp::Prediction p = predicted(gp, q);
      const Gp::Mean m = gp.predict_mean(q).value();
      v.insert(v.end(), {p.mean, p.variance, p.mean_gradient[0], p.variance_gradient[1], m.mean,
                         m.gradient[1]});
    }
    return v;
  };
  const std::vector<double> before = probe();

  REQUIRE(gp.add_point({nan, 0.5}, 1.0) == Status::not_finite);
  REQUIRE(gp.add_point({0.5, inf}, 1.0) == Status::not_finite);
  REQUIRE(gp.add_point({0.5, 0.5}, nan) == Status::not_finite);
  std::vector<double> targets(data.y);
  targets[3] = -inf;
  REQUIRE(gp.set_targets(targets) == Status::not_finite);
  REQUIRE(gp.set_target(3, nan) == Status::not_finite);
  REQUIRE(gp.set_target(12, 1.0) == Status::invalid_argument);
  targets.pop_back();
  REQUIRE(gp.set_targets(targets) == Status::size_mismatch);
  REQUIRE(probe() == before);
}

TEST_CASE("configure rejects non-finite and non-positive hyperparameters, keeping the old ones") {
  const double bad_values[] = {0.0, -0.01, std::numeric_limits<double>::quiet_NaN(),
                               std::numeric_limits<double>::infinity()};
  Gp gp = build(Config{}, responder_data(8, 1800));
  const Gp::Prediction before = predicted(gp, {0.2, 0.9});
  for (const double bad : bad_values) {
    CAPTURE(bad);
    Config c;
    c.kernel.signal_variance = bad;
    REQUIRE(gp.configure(c) == Status::invalid_argument);
    c = Config{};
    c.noise_variance = bad;
    REQUIRE(gp.configure(c) == Status::invalid_argument);
    c = Config{};
    c.kernel.length_scales[1] = bad;
    REQUIRE(gp.configure(c) == Status::invalid_argument);
  }
  Config c;
  c.prior_mean = std::numeric_limits<double>::quiet_NaN();
  REQUIRE(gp.configure(c) == Status::invalid_argument);
  c = Config{};
  c.kernel.kind = static_cast<KernelKind>(7);
  REQUIRE(gp.configure(c) == Status::invalid_argument);
  c = Config{};
  c.mean_kind = static_cast<MeanKind>(9);
  REQUIRE(gp.configure(c) == Status::invalid_argument);
  REQUIRE(max_difference(predicted(gp, {0.2, 0.9}), before) == 0.0);
  REQUIRE(gp.config().kernel.signal_variance == Config{}.kernel.signal_variance);
}

// ---- No heap on the tick path ------------------------------------------------------------

TEST_CASE("a whole 30-point response allocates nothing, with either mean") {
  const DataSet data = responder_data(30, 1900);
  std::vector<double> targets(data.y);
  std::vector<Point> candidates(100, Point{0.3, 0.3});  // a full chunk and a partial one
  std::vector<double> mean(candidates.size());
  std::vector<double> variance(candidates.size());
  Config config = config_for(KernelKind::matern52, 1);
  static Gp gp;              // constructed before the scope opens; ~25 KB, more than a test wants on the stack
  std::size_t failures = 0;  // counted, and asserted after the scope: no Catch2 inside it
  double sink = 0.0;
  std::uint64_t allocations = 0;
  {
    const erm::test::AllocationScope scope;
    for (const MeanKind mean_kind : {MeanKind::fixed, MeanKind::ml_constant}) {
      config.mean_kind = mean_kind;
      failures += gp.configure(config) != Status::ok;
      std::copy(data.y.begin(), data.y.end(), targets.begin());
      for (std::size_t i = 0; i < data.x.size(); ++i) {
        failures += gp.add_point(data.x[i], data.y[i]) != Status::ok;
        for (std::size_t j = 0; j <= i; ++j) targets[j] += 0.1;  // the age penalty moves every target
        failures += gp.set_targets(std::span<const double>(targets.data(), i + 1)) != Status::ok;
        failures += gp.set_target(0, 1.0) != Status::ok;
        const auto p = gp.predict({0.5, 0.5});
        failures += !p.ok();
        sink += p.value().mean + p.value().variance_gradient[1];
        failures += gp.predict_batch(candidates, mean, variance) != Status::ok;
        sink += mean[99] + variance[0] + gp.log_marginal_likelihood();
        const auto m = gp.predict_mean({0.2, 0.7});
        failures += !m.ok();
        sink += m.value().gradient[0];
        failures += gp.predict_mean_batch(candidates, mean) != Status::ok;
        sink += mean[64] + gp.constant_mean();
      }
      gp.clear();
    }
    allocations = scope.allocations();
  }
  REQUIRE(failures == 0);
  REQUIRE(std::isfinite(sink));
  REQUIRE(allocations == 0);
  {
    const erm::test::AllocationScope control;  // the counter does see heap use
    std::vector<double> v(16, 1.0);
    REQUIRE(control.allocations() >= 1);
    REQUIRE(v.size() == 16);
  }
}

// ---- MAP fit -----------------------------------------------------------------------------

namespace {

// log N(y; m, K + sn2 I) by the textbook formula, determinant from an LU factorisation.
double reference_log_marginal_likelihood(const Config& c, const DataSet& data) {
  const auto n = static_cast<Eigen::Index>(data.x.size());
  Eigen::MatrixXd a(n, n);
  Eigen::VectorXd r(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < n; ++j) {
      a(i, j) = reference_kernel<double>(c, data.x[ReferencePosterior<double>::idx(i)],
                                         data.x[ReferencePosterior<double>::idx(j)]);
    }
    a(i, i) += c.noise_variance;
    r(i) = data.y[ReferencePosterior<double>::idx(i)] - c.prior_mean;
  }
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(a);
  return -0.5 * r.dot(lu.solve(r)) - 0.5 * std::log(lu.determinant()) -
         0.5 * static_cast<double>(n) * std::log(2.0 * std::numbers::pi);
}

double log_gamma_pdf(double a, double b, double v) {
  return a * std::log(b) - std::lgamma(a) + (a - 1.0) * std::log(v) - b * v;
}

// A draw from a zero-mean GP with config c at n random inputs, plus observation noise.
DataSet gp_sample(const Config& c, std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  DataSet data;
  for (std::size_t i = 0; i < n; ++i) data.x.push_back({unit(rng), unit(rng)});
  const auto m = static_cast<Eigen::Index>(n);
  Eigen::MatrixXd k(m, m);
  for (Eigen::Index i = 0; i < m; ++i) {
    for (Eigen::Index j = 0; j < m; ++j) {
      k(i, j) = reference_kernel<double>(c, data.x[ReferencePosterior<double>::idx(i)],
                                         data.x[ReferencePosterior<double>::idx(j)]);
    }
  }
  k.diagonal().array() += 1e-10;
  Eigen::VectorXd z(m);
  for (Eigen::Index i = 0; i < m; ++i) z(i) = normal(rng);
  const Eigen::VectorXd f = Eigen::LLT<Eigen::MatrixXd>(k).matrixL() * z;
  for (Eigen::Index i = 0; i < m; ++i) {
    data.y.push_back(f(i) + std::sqrt(c.noise_variance) * normal(rng));
  }
  return data;
}

erm::gp::MapObjective<2> objective(const Config& c, const DataSet& data, const FitOptions& o) {
  return erm::gp::map_objective<2>(data.x, data.y, c, o);
}

}  // namespace

TEST_CASE("log marginal likelihood matches the dense reference formula") {
  FitOptions no_priors;
  no_priors.use_priors = false;
  for (const KernelKind kind : all_kernels) {
    for (std::size_t n : {1, 9, 30}) {
      const Config c = config_for(kind, n);
      const DataSet data = responder_data(n, 2000 + n);
      const double expected = reference_log_marginal_likelihood(c, data);
      const double tolerance = 1e-10 * std::abs(expected);
      const auto o = objective(c, data, no_priors);
      REQUIRE(std::abs(o.log_marginal_likelihood - expected) < tolerance);
      REQUIRE(o.value == o.log_marginal_likelihood);
      REQUIRE(std::abs(build(c, data).log_marginal_likelihood() - expected) < tolerance);

      const auto with_priors = objective(c, data, FitOptions{});
      const double log_prior = log_gamma_pdf(3.0, 6.0, c.kernel.length_scales[0]) +
                               log_gamma_pdf(3.0, 6.0, c.kernel.length_scales[1]) +
                               log_gamma_pdf(2.0, 0.15, c.kernel.signal_variance);
      REQUIRE(std::abs(with_priors.value - expected - log_prior) < tolerance + 1e-12);
    }
  }
}

TEST_CASE("the MAP objective's gradient matches central differences in log space") {
  const double h = 1e-5;
  for (const KernelKind kind : all_kernels) {
    const Config c = config_for(kind, 21);
    const DataSet data = responder_data(21, 2100);
    const auto o = objective(c, data, FitOptions{});
    for (std::size_t i = 0; i < 3; ++i) {
      Config up = c;
      Config down = c;
      double& u = i < 2 ? up.kernel.length_scales[i] : up.kernel.signal_variance;
      double& d = i < 2 ? down.kernel.length_scales[i] : down.kernel.signal_variance;
      u *= std::exp(h);
      d *= std::exp(-h);
      const double fd =
          (objective(up, data, FitOptions{}).value - objective(down, data, FitOptions{}).value) /
          (2 * h);
      CAPTURE(erm::gp::to_string(kind), i, fd, o.gradient[i]);
      REQUIRE(std::abs(fd - o.gradient[i]) < 1e-6 * (1.0 + std::abs(fd)));
    }
  }
}

// Truth: anisotropic length-scales (0.15, 0.6), away from the prior's mode 1/3 so that only the
// likelihood can put them there; sf2 = 1, sn2 = 0.01, 60 points. Over 40 seeds the fit gave
// l1 in [0.10, 0.26], l2 in [0.33, 0.79], sf2 in [0.28, 2.0]: the bands below hold those
// with a little room, and the ordering l1 < l2 always held.
TEST_CASE("MAP fit recovers known length-scales from a GP sample") {
  Config truth;
  truth.kernel.signal_variance = 1.0;
  truth.kernel.length_scales = {0.15, 0.6};
  truth.noise_variance = 0.01;
  for (std::uint64_t seed : {1, 2, 3}) {
    CAPTURE(seed);
    const DataSet data = gp_sample(truth, 60, 2200 + seed);
    Config initial = truth;
    initial.kernel.length_scales = {1.0, 1.0};
    initial.kernel.signal_variance = 0.1;
    const auto fit = erm::gp::fit_hyperparameters<2>(data.x, data.y, initial);
    REQUIRE(fit.status == Status::ok);
    const auto& k = fit.config.kernel;
    CAPTURE(k.length_scales[0], k.length_scales[1], k.signal_variance);
    REQUIRE(k.length_scales[0] > 0.09);
    REQUIRE(k.length_scales[0] < 0.28);
    REQUIRE(k.length_scales[1] > 0.3);
    REQUIRE(k.length_scales[1] < 0.9);
    REQUIRE(k.length_scales[0] < k.length_scales[1]);
    REQUIRE(k.signal_variance > 0.25);
    REQUIRE(k.signal_variance < 2.5);
    REQUIRE(fit.config.noise_variance == truth.noise_variance);  // noise stays fixed
  }
}

TEST_CASE("MAP fit is at least as good as every point of a coarse hyperparameter grid") {
  const Config responder_scale;  // sf2 = sn2 = 0.01, as on the tick path
  const DataSet data = gp_sample(responder_scale, 30, 2300);
  const auto fit = erm::gp::fit_hyperparameters<2>(data.x, data.y, responder_scale);
  REQUIRE(fit.status == Status::ok);
  double best_grid = -std::numeric_limits<double>::infinity();
  for (const double l0 : {0.05, 0.1, 0.2, 0.4, 0.8, 1.6, 3.2}) {
    for (const double l1 : {0.05, 0.1, 0.2, 0.4, 0.8, 1.6, 3.2}) {
      for (const double sf2 : {1e-3, 3e-3, 1e-2, 3e-2, 0.1, 0.3}) {
        Config c = responder_scale;
        c.kernel.length_scales = {l0, l1};
        c.kernel.signal_variance = sf2;
        best_grid = std::max(best_grid, objective(c, data, FitOptions{}).value);
      }
    }
  }
  CAPTURE(best_grid, fit.objective.value);
  REQUIRE(fit.objective.value >= best_grid);
  REQUIRE(fit.objective.value == objective(fit.config, data, FitOptions{}).value);
}

TEST_CASE("MAP fit refuses bad data and options") {
  const DataSet data = responder_data(5, 2400);
  const std::vector<double> short_y(data.y.begin(), data.y.end() - 1);
  REQUIRE(erm::gp::fit_hyperparameters<2>(data.x, short_y, Config{}).status ==
          Status::size_mismatch);
  REQUIRE(erm::gp::fit_hyperparameters<2>({}, {}, Config{}).status == Status::empty);
  DataSet bad = data;
  bad.y[2] = std::numeric_limits<double>::quiet_NaN();
  REQUIRE(erm::gp::fit_hyperparameters<2>(bad.x, bad.y, Config{}).status == Status::not_finite);
  FitOptions o;
  o.min_length_scale = 2.0;
  o.max_length_scale = 1.0;
  REQUIRE(erm::gp::fit_hyperparameters<2>(data.x, data.y, Config{}, o).status ==
          Status::invalid_argument);
  Config c;
  c.noise_variance = 0.0;
  REQUIRE(erm::gp::fit_hyperparameters<2>(data.x, data.y, c).status == Status::invalid_argument);
}

// ---- The ML constant mean (METHOD.md section 8, D2) --------------------------------------

namespace {

// BoTorch's ConstantMean at its maximum-likelihood value by the textbook generalised-least-
// squares formula, m = 1^T A^-1 y / 1^T A^-1 1, with A = K + diag(sn2 + jitter) built densely
// and solved by LU (the GP uses its own Cholesky factor and w = L^-1 1).
template <class S>
S reference_ml_mean(const Config& c, const DataSet& data, const std::vector<double>& jitter) {
  const auto n = static_cast<Eigen::Index>(data.x.size());
  const auto at = [](Eigen::Index i) { return static_cast<std::size_t>(i); };
  MatX<S> a(n, n);
  VecX<S> y(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < n; ++j) a(i, j) = reference_kernel<S>(c, data.x[at(i)], data.x[at(j)]);
    a(i, i) += S(c.noise_variance) + S(jitter[at(i)]);
    y(i) = S(data.y[at(i)]);
  }
  const Eigen::PartialPivLU<MatX<S>> lu(a);
  const VecX<S> a_inv_ones = lu.solve(VecX<S>::Ones(n));
  return a_inv_ones.dot(y) / a_inv_ones.sum();
}

// config_for's kernels with the ML constant; its prior_mean (0 or 3) must then be ignored.
Config ml_config(KernelKind kind, std::uint64_t seed) {
  Config c = config_for(kind, seed);
  c.mean_kind = MeanKind::ml_constant;
  return c;
}

// The same kernel with the mean fixed at m: what the reference posterior is evaluated with.
Config fixed_at(Config c, double m) {
  c.mean_kind = MeanKind::fixed;
  c.prior_mean = m;
  return c;
}

}  // namespace

TEST_CASE("ML constant mean: m, the posterior and the likelihood match the dense reference, n = 1..30") {
  std::vector<double> batch_mean, batch_variance, batch_mean_only;
  for (const KernelKind kind : all_kernels) {
    CAPTURE(erm::gp::to_string(kind));
    for (std::size_t n = 1; n <= Gp::capacity; ++n) {
      CAPTURE(n);
      const Config c = ml_config(kind, n);
      const DataSet data = responder_data(n, 3000 + n);
      Gp gp = build(c, data);
      const std::vector<double> jitter = jitters(gp);
      for (const double j : jitter) REQUIRE(j == 0.0);
      const double m = reference_ml_mean<double>(c, data, jitter);
      CAPTURE(m, gp.constant_mean());
      REQUIRE(std::abs(gp.constant_mean() - m) < reference_tolerance);

      // Every prediction path, against the textbook posterior with the mean fixed at m.
      const ReferencePosterior<double> reference(fixed_at(c, m), data, jitter);
      const std::vector<Point> at = queries(data, 3100 + n);
      REQUIRE(compare_posteriors(gp, reference, at).all() < reference_tolerance);
      batch_mean.resize(at.size());
      batch_variance.resize(at.size());
      batch_mean_only.resize(at.size());
      REQUIRE(gp.predict_batch(at, batch_mean, batch_variance) == Status::ok);
      REQUIRE(gp.predict_mean_batch(at, batch_mean_only) == Status::ok);
      for (std::size_t q = 0; q < at.size(); ++q) {
        const double expected = reference.at(at[q]).mean;
        REQUIRE(std::abs(batch_mean[q] - expected) < reference_tolerance);
        REQUIRE(std::abs(batch_mean_only[q] - expected) < reference_tolerance);
        if (kind != KernelKind::matern32) {
          REQUIRE(std::abs(gp.predict_mean_curvature(at[q]).value().mean - expected) < reference_tolerance);
        }
      }

      // The likelihood is the fixed-mean one at m, and m maximises it over constants.
      const double lml = reference_log_marginal_likelihood(fixed_at(c, m), data);
      REQUIRE(std::abs(gp.log_marginal_likelihood() - lml) < 1e-10 * std::abs(lml));
      for (const double step : {-0.05, 0.05}) {
        REQUIRE(reference_log_marginal_likelihood(fixed_at(c, m + step), data) < lml);
      }

      // Switching a GP that holds the points from the fixed mean gives the fresh ML GP.
      if (n % 5 == 0) {
        Gp switched = build(fixed_at(c, 0.0), data);
        REQUIRE(switched.configure(c) == Status::ok);
        REQUIRE(switched.constant_mean() == gp.constant_mean());
        for (const Point& q : at) REQUIRE(posterior_difference(switched, gp, q) < 1e-13);
      }
    }
  }
}

TEST_CASE("ML constant mean: zero with no data, the target itself with one point, zero again after clear") {
  Config c;
  c.mean_kind = MeanKind::ml_constant;
  c.prior_mean = 2.0;  // not used by the ML constant
  Gp gp;
  REQUIRE(gp.configure(c) == Status::ok);
  const auto require_flat = [&](double m) {
    REQUIRE(gp.constant_mean() == m);
    for (const Point& q : {Point{0.3, 0.4}, Point{5.0, -5.0}}) {
      REQUIRE(predicted(gp, q).mean == Approx(m).margin(1e-15));
      REQUIRE(gp.predict_mean(q).value().mean == Approx(m).margin(1e-15));
    }
  };
  require_flat(0.0);
  REQUIRE(predicted(gp, {0.3, 0.4}).variance == c.kernel.signal_variance);
  REQUIRE(gp.log_marginal_likelihood() == 0.0);

  // One point: m = 1^T A^-1 y / 1^T A^-1 1 = y, so the residual is 0 and the posterior flat.
  REQUIRE(gp.add_point({0.3, 0.4}, 3.7) == Status::ok);
  REQUIRE(gp.constant_mean() == Approx(3.7).epsilon(1e-15));
  require_flat(gp.constant_mean());
  REQUIRE(gp.weights()[0] == Approx(0.0).margin(1e-12));

  gp.clear();
  require_flat(0.0);
  // And the fixed mode, selected again, is back at its prior mean.
  REQUIRE(gp.configure(fixed_at(c, 2.0)) == Status::ok);
  require_flat(2.0);
}

TEST_CASE("ML constant mean: adding c to every target moves m by c and the posterior mean by c") {
  // m is equivariant (1^T A^-1 (y + c 1) / 1^T A^-1 1 = m + c), so the residuals y - m, the
  // weights and the posterior's shape do not change: the mean moves by c everywhere, its
  // gradient and the variance not at all. Tolerance: rounding of the re-solve, far below 1e-10.
  // Positive control: with a fixed mean the prediction far from the data stays at prior_mean.
  constexpr double shift = 7.25;
  const Point far{100.0, -100.0};  // beyond every kernel's reach at these length-scales
  for (const KernelKind kind : all_kernels) {
    for (std::size_t n : {1, 7, 30}) {
      CAPTURE(erm::gp::to_string(kind), n);
      const Config c = ml_config(kind, 40 + n);
      const DataSet data = responder_data(n, 3200 + n);
      Gp gp = build(c, data);
      const double m = gp.constant_mean();
      const std::vector<Point> at = queries(data, 3300 + n);
      std::vector<Gp::Prediction> before;
      before.reserve(at.size());
      for (const Point& q : at) before.push_back(predicted(gp, q));

      DataSet shifted = data;
      for (double& y : shifted.y) y += shift;
      REQUIRE(gp.set_targets(shifted.y) == Status::ok);
      REQUIRE(std::abs(gp.constant_mean() - (m + shift)) < 1e-12);
      for (std::size_t q = 0; q < at.size(); ++q) {
        const Gp::Prediction p = predicted(gp, at[q]);
        REQUIRE(std::abs(p.mean - (before[q].mean + shift)) < 1e-11);
        REQUIRE(std::abs(p.mean_gradient[0] - before[q].mean_gradient[0]) < 1e-9);
        REQUIRE(std::abs(p.mean_gradient[1] - before[q].mean_gradient[1]) < 1e-9);
        REQUIRE(p.variance == before[q].variance);  // the factor does not see targets
        REQUIRE(p.variance_gradient == before[q].variance_gradient);
      }
      REQUIRE(predicted(gp, far).mean == Approx(m + shift).margin(1e-12));
      // Re-targeting recomputed m: the same as a GP built with the shifted targets.
      const Gp fresh = build(c, shifted);
      for (const Point& q : at) REQUIRE(posterior_difference(gp, fresh, q) < 1e-12);

      Gp fixed = build(fixed_at(c, 0.0), data);
      REQUIRE(fixed.set_targets(shifted.y) == Status::ok);
      REQUIRE(predicted(fixed, far).mean == Approx(0.0).margin(1e-12));  // the control: it stays
    }
  }
}

// As the fixed-mean test with tiny noise above: the jittered factor is exactly that of a model
// with noise sn2 + delta_i, so the long-double reference with those jitters is the truth; m,
// like the posterior mean, is then known only to ~eps (sf2 + sn2) / sn2 relative to the targets.
TEST_CASE("ML constant mean: jittered duplicates with tiny noise agree with the long-double reference") {
  for (const KernelKind kind : all_kernels) {
    for (const double offset : {0.0, 1e-9}) {
      for (std::size_t n = 2; n <= Gp::capacity; n += 4) {
        CAPTURE(erm::gp::to_string(kind), offset, n);
        Config c = ml_config(kind, n);
        c.noise_variance = 1e-14;
        const DataSet data = with_duplicates(responder_data(n, 3400 + n), offset);
        require_jittered_build(c, data);
        const Gp gp = build(c, data);
        const std::vector<double> jitter = jitters(gp);
        const long double m = reference_ml_mean<long double>(c, data, jitter);
        const double bound = std::numeric_limits<double>::epsilon() *
                             (c.kernel.signal_variance + c.noise_variance) / c.noise_variance;
        double target_scale = 1.0;
        for (const double y : data.y) target_scale = std::max(target_scale, std::abs(y));
        CAPTURE(static_cast<double>(m), gp.constant_mean());
        REQUIRE(std::isfinite(gp.constant_mean()));
        REQUIRE(std::abs(gp.constant_mean() - static_cast<double>(m)) < bound * target_scale);
        const ReferencePosterior<long double> reference(fixed_at(c, static_cast<double>(m)), data, jitter);
        const Differences d = compare_posteriors(gp, reference, queries(data, 3500 + n));
        REQUIRE(d.mean < bound * d.mean_scale);
        REQUIRE(d.mean_gradient < bound * d.mean_gradient_scale);
        REQUIRE(d.variance < reference_tolerance);
        REQUIRE(d.variance_gradient < reference_tolerance);
        REQUIRE(d.mean_only < bound * d.mean_scale);
        REQUIRE(d.mean_only_gradient < bound * d.mean_gradient_scale);
      }
    }
  }
}

TEST_CASE("MAP objective with the ML constant: the likelihood profiled over m, and its gradient") {
  FitOptions no_priors;
  no_priors.use_priors = false;
  for (const KernelKind kind : all_kernels) {
    for (std::size_t n : {1, 9, 30}) {
      CAPTURE(erm::gp::to_string(kind), n);
      const Config c = ml_config(kind, n);
      const DataSet data = responder_data(n, 3600 + n);
      const double m = reference_ml_mean<double>(c, data, std::vector<double>(n, 0.0));
      const double expected = reference_log_marginal_likelihood(fixed_at(c, m), data);
      const auto o = objective(c, data, no_priors);
      REQUIRE(std::abs(o.mean - m) < reference_tolerance);
      REQUIRE(std::abs(o.log_marginal_likelihood - expected) < 1e-10 * std::abs(expected));
      REQUIRE(std::abs(build(c, data).log_marginal_likelihood() - expected) < 1e-10 * std::abs(expected));
    }
    // The fixed-mean gradient formula at m(theta) is the profiled objective's gradient (m's
    // own change drops out, d lml / dm = 0 there): central differences of the profiled value,
    // m re-fitted at each theta, must agree. Step and bound as in the fixed-mean test.
    const double h = 1e-5;
    const Config c = ml_config(kind, 21);
    const DataSet data = responder_data(21, 3700);
    const auto o = objective(c, data, FitOptions{});
    for (std::size_t i = 0; i < 3; ++i) {
      Config up = c;
      Config down = c;
      double& u = i < 2 ? up.kernel.length_scales[i] : up.kernel.signal_variance;
      double& d = i < 2 ? down.kernel.length_scales[i] : down.kernel.signal_variance;
      u *= std::exp(h);
      d *= std::exp(-h);
      const auto ou = objective(up, data, FitOptions{});
      const auto od = objective(down, data, FitOptions{});
      REQUIRE(ou.mean != od.mean);  // m does move with theta
      const double fd = (ou.value - od.value) / (2 * h);
      CAPTURE(erm::gp::to_string(kind), i, fd, o.gradient[i]);
      REQUIRE(std::abs(fd - o.gradient[i]) < 1e-6 * (1.0 + std::abs(fd)));
    }
  }
}

// ---- MAP fit on the tick path ------------------------------------------------------------

TEST_CASE("the likelihood gradient from the GP's factor matches the dense reference, both means") {
  // The reference: map_objective's Eigen gradient (full A^-1), itself checked against central
  // differences above. Same formula, independent algebra: agreement to rounding.
  FitOptions no_priors;
  no_priors.use_priors = false;
  for (const KernelKind kind : all_kernels) {
    for (const MeanKind mean_kind : {MeanKind::fixed, MeanKind::ml_constant}) {
      for (std::size_t n : {1, 2, 9, 30}) {
        CAPTURE(erm::gp::to_string(kind), erm::gp::to_string(mean_kind), n);
        Config c = config_for(kind, 50 + n);
        c.mean_kind = mean_kind;
        const DataSet data = responder_data(n, 3800 + n);
        const auto expected = objective(c, data, no_priors).gradient;
        const auto got = build(c, data).log_marginal_likelihood_gradient();
        for (std::size_t i = 0; i < 3; ++i) {
          CAPTURE(i, got[i], expected[i]);
          REQUIRE(std::abs(got[i] - expected[i]) < 1e-9 * (1.0 + std::abs(expected[i])));
        }
      }
    }
  }
  REQUIRE(Gp{}.log_marginal_likelihood_gradient() == std::array<double, 3>{});
}

namespace {

// Projected gradient of the reference objective (map_objective, Eigen) at c: a coordinate at
// a bound of `o` whose gradient points out of the box does not count.
double reference_projected_gradient(const Config& c, const DataSet& data, const FitOptions& o) {
  const auto g = objective(c, data, o).gradient;
  const double theta[3] = {std::log(c.kernel.length_scales[0]), std::log(c.kernel.length_scales[1]),
                           std::log(c.kernel.signal_variance)};
  const double lower[3] = {std::log(o.min_length_scale), std::log(o.min_length_scale), std::log(o.min_signal_variance)};
  const double upper[3] = {std::log(o.max_length_scale), std::log(o.max_length_scale), std::log(o.max_signal_variance)};
  double worst = 0.0;
  for (std::size_t i = 0; i < 3; ++i) {
    const bool held = (theta[i] <= lower[i] + 1e-12 && g[i] < 0.0) || (theta[i] >= upper[i] - 1e-12 && g[i] > 0.0);
    if (!held) worst = std::max(worst, std::abs(g[i]));
  }
  return worst;
}

}  // namespace

// The reference: the offline fit (Eigen + NLopt, four starts, the initial one among them).
// 12 data sets per mean, half GP samples at the responder's scale, half responder-like
// penalised rates (whose fits go to sf2 ~ 10-100), from the responder's l = 0.1, sf2 = 0.01.
// Measured when written: the tick fit ended within 1e-13 of the offline optimum in all 12 with
// the ML mean and 10 of 12 with the fixed one; in the other two it ended in another local
// maximum (0.27 and 2.2 nats lower), from which the offline fit's other starts escape.
// Required: every end point a stationary point of the reference objective (projected
// gradient <= 1e-5), its value the reference's value there; the offline optimum reached
// (1e-9 relative) in all 12 with the ML mean and at least 10 with the fixed; never above it.
TEST_CASE("tick-path MAP fit: stationary points of the reference objective, mostly its optimum") {
  for (const MeanKind mean_kind : {MeanKind::fixed, MeanKind::ml_constant}) {
    std::size_t reached = 0;
    for (std::uint64_t seed = 1; seed <= 12; ++seed) {
      Config initial;
      initial.kernel.length_scales = {0.1, 0.1};
      initial.mean_kind = mean_kind;
      const std::size_t n = 5 + (seed * 7) % 26;
      const DataSet data =
          seed % 2 == 0 ? responder_data(n, 3900 + seed) : gp_sample(Config{}, n, 3900 + seed);
      const auto offline = erm::gp::fit_hyperparameters<2>(data.x, data.y, initial);
      REQUIRE(offline.status == Status::ok);
      Gp gp = build(initial, data);
      const auto tick = erm::gp::tick_map_fit(gp, FitOptions{}, 100);
      CAPTURE(erm::gp::to_string(mean_kind), seed, n, tick.objective, offline.objective.value, tick.iterations);
      REQUIRE(tick.status == Status::ok);
      REQUIRE(tick.converged);
      const double scale = 1.0 + std::abs(offline.objective.value);
      REQUIRE(std::abs(objective(gp.config(), data, FitOptions{}).value - tick.objective) < 1e-10 * scale);
      REQUIRE(reference_projected_gradient(gp.config(), data, FitOptions{}) < 1e-5);
      REQUIRE(tick.objective <= offline.objective.value + 1e-9 * scale);
      reached += tick.objective >= offline.objective.value - 1e-9 * scale ? 1 : 0;
    }
    CAPTURE(erm::gp::to_string(mean_kind), reached);
    REQUIRE(reached >= (mean_kind == MeanKind::ml_constant ? 12u : 10u));
  }
}

// As in the responder: one point more and every target one step older at each step, the fit
// warm-started from the last, at most 8 iterations. 10 responses of 30 steps, ML mean, the
// offline fit from scratch at every step as the reference. Measured when written: median gap
// to the offline optimum 3e-5 nats (with 4 iterations 0.08, with 16 below 1e-13); the largest
// ones (up to 15 nats) and a few negative ones (down to -1.8: the warm start holds a better
// maximum than the offline starts find) are other local maxima. Required: the median gap
// below 1e-3; every fit bounded, no worse than its start, the GP left at the value reported;
// no heap use.
TEST_CASE("tick-path MAP fit, warm-started along responses: bounded, allocation-free, near the optimum") {
  constexpr std::size_t kIterations = 8;
  const std::size_t max_evaluations = 2 + kIterations * (erm::gp::kTickFitMaxHalvings + 1);
  std::vector<double> gaps;
  std::uint64_t allocations = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    Config initial;
    initial.kernel.length_scales = {0.1, 0.1};
    initial.mean_kind = MeanKind::ml_constant;
    const DataSet last = responder_data(30, 4000 + seed);
    Gp gp = build(initial, {});
    for (std::size_t n = 1; n <= 30; ++n) {
      DataSet data = responder_data(n, 4000 + seed);  // targets with ages n .. 1
      data.x.assign(last.x.begin(), last.x.begin() + static_cast<std::ptrdiff_t>(n));
      REQUIRE(usable(gp.add_point(data.x[n - 1], data.y[n - 1])));
      REQUIRE(gp.set_targets(data.y) == Status::ok);
      if (n < 2) continue;
      const double start = erm::gp::map_objective_value(gp, FitOptions{});
      erm::test::AllocationScope scope;
      const auto tick = erm::gp::tick_map_fit(gp, FitOptions{}, kIterations);
      allocations += scope.allocations();
      CAPTURE(seed, n, start, tick.objective, tick.iterations, tick.evaluations);
      REQUIRE(tick.status == Status::ok);
      REQUIRE(tick.iterations <= kIterations);
      REQUIRE(tick.evaluations <= max_evaluations);
      REQUIRE(tick.objective >= start);
      REQUIRE(erm::gp::map_objective_value(gp, FitOptions{}) == tick.objective);
      gaps.push_back(erm::gp::fit_hyperparameters<2>(data.x, data.y, initial).objective.value - tick.objective);
    }
  }
  std::sort(gaps.begin(), gaps.end());
  CAPTURE(gaps.front(), gaps[gaps.size() / 2], gaps.back());
  REQUIRE(gaps[gaps.size() / 2] < 1e-3);
  REQUIRE(allocations == 0);
  {
    const erm::test::AllocationScope control;  // the counter does see heap use
    std::vector<double> v(16, 1.0);
    REQUIRE(control.allocations() >= 1);
    REQUIRE(v.size() == 16);
  }
}

TEST_CASE("tick-path MAP fit refuses no data and bad options, leaving the GP as it was") {
  Gp empty;
  REQUIRE(erm::gp::tick_map_fit(empty, FitOptions{}, 8).status == Status::empty);
  REQUIRE(empty.config().kernel.length_scales == Config{}.kernel.length_scales);
  Gp gp = build(Config{}, responder_data(6, 4100));
  const Gp::Prediction before = predicted(gp, {0.4, 0.2});
  FitOptions bad;
  bad.min_length_scale = 2.0;
  bad.max_length_scale = 1.0;
  REQUIRE(erm::gp::tick_map_fit(gp, bad, 8).status == Status::invalid_argument);
  REQUIRE(max_difference(predicted(gp, {0.4, 0.2}), before) == 0.0);
  // Zero iterations: the start, clamped into the box, and nothing else.
  const auto none = erm::gp::tick_map_fit(gp, FitOptions{}, 0);
  REQUIRE(none.status == Status::ok);
  REQUIRE(none.iterations == 0);
  REQUIRE(none.evaluations == 0);
  REQUIRE(max_difference(predicted(gp, {0.4, 0.2}), before) == 0.0);
}

TEST_CASE("exp_nonpositive is within 2 ulp of std::exp on [-708, 0] and 0 below") {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> wide(-708.0, 0.0);
  std::uniform_real_distribution<double> narrow(-1e-3, 0.0);
  double worst_ulps = 0.0;
  for (int i = 0; i < 200000; ++i) {
    const double x = i % 2 == 0 ? wide(rng) : narrow(rng);
    const double exact = std::exp(x);
    const double ulp = std::nextafter(exact, 2.0 * exact + 1.0) - exact;
    worst_ulps = std::max(worst_ulps, std::abs(erm::gp::exp_nonpositive(x) - exact) / ulp);
  }
  CAPTURE(worst_ulps);
  REQUIRE(worst_ulps <= 2.0);
  REQUIRE(erm::gp::exp_nonpositive(0.0) == 1.0);
  REQUIRE(erm::gp::exp_nonpositive(-std::log(2.0)) == Approx(0.5).epsilon(1e-15));
  REQUIRE(erm::gp::exp_nonpositive(-709.0) == 0.0);
  REQUIRE(erm::gp::exp_nonpositive(-std::numeric_limits<double>::infinity()) == 0.0);
}

TEST_CASE("mean curvature: Hessian against central differences of the gradient") {
  // h = 1e-5 on inputs in [0, 1] with length-scales >= 0.1: the difference quotient's
  // truncation error ~ h^2 |third derivative| ~ 1e-10 * 1e4 = 1e-6 relative at worst.
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> box(0.0, 1.0);
  std::normal_distribution<double> target(0.0, 5.0);
  for (const auto kind : {erm::gp::KernelKind::matern52, erm::gp::KernelKind::squared_exponential}) {
    erm::gp::GaussianProcess<30, 2> gp;
    erm::gp::GpConfig<2> config;
    config.kernel.kind = kind;
    config.kernel.length_scales = {0.1, 0.2};
    config.prior_mean = 0.3;
    REQUIRE(gp.configure(config) == erm::base::Status::ok);
    for (int j = 0; j < 25; ++j) (void)gp.add_point({box(rng), box(rng)}, target(rng));
    for (int trial = 0; trial < 50; ++trial) {
      const std::array<double, 2> x{box(rng), box(rng)};
      const auto c = gp.predict_mean_curvature(x);
      REQUIRE(c.ok());
      const auto plain = gp.predict_mean(x).value();
      REQUIRE(c.value().mean == Approx(plain.mean).margin(1e-12));
      REQUIRE(c.value().gradient[0] == Approx(plain.gradient[0]).margin(1e-10));
      REQUIRE(c.value().gradient[1] == Approx(plain.gradient[1]).margin(1e-10));
      const double h = 1e-5;
      double scale = 1e-300;
      for (const auto& row : c.value().hessian)
        for (double v : row) scale = std::max(scale, std::abs(v));
      for (std::size_t d = 0; d < 2; ++d) {
        auto up = x, down = x;
        up[d] += h;
        down[d] -= h;
        const auto gu = gp.predict_mean(up).value().gradient;
        const auto gd = gp.predict_mean(down).value().gradient;
        for (std::size_t e = 0; e < 2; ++e) {
          CAPTURE(erm::gp::to_string(kind), d, e);
          REQUIRE(c.value().hessian[d][e] == Approx((gu[e] - gd[e]) / (2 * h)).margin(1e-6 * scale));
        }
      }
      REQUIRE(c.value().hessian[0][1] == c.value().hessian[1][0]);
    }
  }
  erm::gp::GaussianProcess<30, 2> m32;
  erm::gp::GpConfig<2> config;
  config.kernel.kind = erm::gp::KernelKind::matern32;
  REQUIRE(m32.configure(config) == erm::base::Status::ok);
  REQUIRE(m32.predict_mean_curvature({0.5, 0.5}).status() == erm::base::Status::invalid_argument);
}
