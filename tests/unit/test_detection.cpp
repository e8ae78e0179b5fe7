#include <catch2/catch.hpp>

#include <Eigen/QR>
#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "algorithms/detection/emergency_detector.hpp"
#include "algorithms/detection/quadratic_fit.hpp"
#include "algorithms/detection/reconstruction_error.hpp"
#include "tests/support/alloc_counter.hpp"

using erm::base::RingBuffer;
using erm::base::Status;
using erm::detection::DetectorConfig;
using erm::detection::EmergencyDetector;
using erm::detection::QuadraticFit;

namespace {

// Fits through a fresh window holding `ys`.
QuadraticFit fitted(const std::vector<double>& ys) {
  RingBuffer<double, 64> window;
  for (double y : ys) (void)window.push(y);
  QuadraticFit fit(ys.size());
  fit.fit(window);
  return fit;
}

// Feeds a whole series, returns the last detection.
erm::detection::Detection run(EmergencyDetector& d, const std::vector<double>& errors) {
  erm::detection::Detection last;
  for (double e : errors) {
    const auto r = d.step(e);
    REQUIRE(r.ok());
    last = r.value();
  }
  return last;
}

std::vector<double> linear(double a, double b, int n) {  // a + b*i, i = 1..n
  std::vector<double> ys;
  for (int i = 1; i <= n; ++i) ys.push_back(a + b * i);
  return ys;
}

}  // namespace

TEST_CASE("quadratic fit recovers exact quadratics and extrapolates them exactly") {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> coef(-3.0, 3.0);
  for (std::size_t n = 3; n <= EmergencyDetector::kMaxWindow; ++n) {
    for (int trial = 0; trial < 20; ++trial) {
      const double b0 = 30.0 + 10.0 * coef(rng), b1 = coef(rng), b2 = 0.1 * coef(rng);
      std::vector<double> ys;
      for (std::size_t i = 1; i <= n; ++i) {
        const double x = static_cast<double>(i);
        ys.push_back(b0 + b1 * x + b2 * x * x);
      }
      const QuadraticFit fit = fitted(ys);
      CAPTURE(n, b0, b1, b2);
      REQUIRE(fit.b0() == Approx(b0).margin(1e-9));
      REQUIRE(fit.b1() == Approx(b1).margin(1e-9));
      REQUIRE(fit.b2() == Approx(b2).margin(1e-9));
      const double ahead = static_cast<double>(n) + 7.0;
      REQUIRE(fit.at(ahead) == Approx(b0 + b1 * ahead + b2 * ahead * ahead).margin(1e-9));
    }
  }
}

TEST_CASE("quadratic fit of noisy data equals a dense least-squares solve") {
  // Independent reference: Householder QR on the Vandermonde matrix [1 i i^2].
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0.0, 3.0);
  for (std::size_t n : {3u, 4u, 15u, 31u, 64u}) {
    Eigen::MatrixXd v(n, 3);
    Eigen::VectorXd y(n);
    std::vector<double> ys;
    for (std::size_t i = 0; i < n; ++i) {
      const double x = static_cast<double>(i + 1);
      v(static_cast<Eigen::Index>(i), 0) = 1.0;
      v(static_cast<Eigen::Index>(i), 1) = x;
      v(static_cast<Eigen::Index>(i), 2) = x * x;
      ys.push_back(25.0 + 0.3 * x + noise(rng));
      y(static_cast<Eigen::Index>(i)) = ys.back();
    }
    const Eigen::Vector3d b = v.householderQr().solve(y);
    const QuadraticFit fit = fitted(ys);
    CAPTURE(n);
    REQUIRE(fit.b0() == Approx(b(0)).margin(1e-9));
    REQUIRE(fit.b1() == Approx(b(1)).margin(1e-9));
    REQUIRE(fit.b2() == Approx(b(2)).margin(1e-9));
  }
}

TEST_CASE("detector: a flat nominal error never fires; the margin is the gap to ULe") {
  EmergencyDetector d;
  REQUIRE(d.configure({15, 7, 3, 35.0}) == Status::ok);
  const auto last = run(d, std::vector<double>(100, 30.0));
  REQUIRE(last.ready);
  REQUIRE_FALSE(last.fired);
  REQUIRE(last.margin == Approx(-5.0).margin(1e-9));
}

TEST_CASE("detector: a linear ramp, worked by hand") {
  // e_i = 30 + 0.25 i over the window i = 1..15. The fit is the line itself, so the
  // extrapolated values at i = 20, 21, 22 (K = 7 ahead, q = 3) are 35, 35.25, 35.5.
  const auto ramp = linear(30.0, 0.25, 15);
  struct Case {
    std::size_t q;
    double ule;
    bool fires;
    double margin;
  };
  const Case cases[] = {
      {1, 35.1, true, 0.4},    // only 35.5 must exceed
      {2, 35.1, true, 0.15},   // 35.25 and 35.5
      {3, 35.1, false, -0.1},  // 35.0 does not exceed 35.1
      {3, 34.9, true, 0.1},
  };
  for (const Case& c : cases) {
    EmergencyDetector d;
    REQUIRE(d.configure({15, 7, c.q, c.ule}) == Status::ok);
    const auto last = run(d, ramp);
    CAPTURE(c.q, c.ule);
    REQUIRE(last.fired == c.fires);
    REQUIRE(last.margin == Approx(c.margin).margin(1e-9));
  }
}

TEST_CASE("detector: errors above ULe but falling fast do not fire") {
  // 64 - 2i: 62 ... 34 in the window; extrapolated 24, 22, 20 at i = 20..22.
  EmergencyDetector d;
  REQUIRE(d.configure({15, 7, 3, 35.0}) == Status::ok);
  const auto last = run(d, linear(64.0, -2.0, 15));
  REQUIRE_FALSE(last.fired);
  REQUIRE(last.margin == Approx(20.0 - 35.0).margin(1e-9));
}

TEST_CASE("detector: curvature fires before the threshold is crossed") {
  // e_i = 30 + 0.05 (i - 1)^2: the newest value is 39.8, below ULe = 40, yet the parabola
  // reaches 30 + 0.05 * 19^2 = 48.05 at i = 20, the lowest of the last three extrapolated values.
  std::vector<double> ys;
  for (int i = 1; i <= 15; ++i) ys.push_back(30.0 + 0.05 * (i - 1) * (i - 1));
  EmergencyDetector d;
  REQUIRE(d.configure({15, 7, 3, 40.0}) == Status::ok);
  const auto last = run(d, ys);
  REQUIRE(ys.back() < 40.0);
  REQUIRE(last.fired);
  REQUIRE(last.margin == Approx(48.05 - 40.0).margin(1e-9));
}

TEST_CASE("detector: the window slides, so old errors stop counting") {
  EmergencyDetector d;
  REQUIRE(d.configure({15, 7, 3, 35.0}) == Status::ok);
  auto series = linear(30.0, 0.25, 15);                 // fires (see the ramp case, ULe 34.9)
  for (int i = 0; i < 15; ++i) series.push_back(30.0);  // then 15 flat ticks push it out
  const auto last = run(d, series);
  REQUIRE_FALSE(last.fired);
  REQUIRE(last.margin == Approx(-5.0).margin(1e-9));
}

TEST_CASE("detector cannot fire before the window is full") {
  EmergencyDetector d;
  REQUIRE(d.configure({15, 7, 3, 35.0}) == Status::ok);
  for (int i = 0; i < 14; ++i) {
    const auto r = d.step(12000.0);
    REQUIRE(r.ok());
    REQUIRE_FALSE(r.value().ready);
    REQUIRE_FALSE(r.value().fired);
  }
  const auto r = d.step(12000.0);
  REQUIRE(r.value().ready);
  REQUIRE(r.value().fired);
  d.reset();
  REQUIRE_FALSE(d.step(12000.0).value().ready);
}

TEST_CASE("detector refuses non-finite and impossible values without storing them") {
  EmergencyDetector d;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  (void)d.step(30.0);
  REQUIRE(d.step(nan).status() == Status::not_finite);
  REQUIRE(d.step(inf).status() == Status::not_finite);
  REQUIRE(d.step(-inf).status() == Status::not_finite);
  REQUIRE(d.step(-12288.5).status() == Status::invalid_argument);  // a residual beyond any e_t
  REQUIRE(d.step(12288.5).status() == Status::invalid_argument);   // above 12,288 values x 1
  REQUIRE(d.window().size() == 1);
  REQUIRE(d.step(12288.0).ok());
  REQUIRE(d.step(-0.5).ok());  // a residual below the nominal baseline
  REQUIRE(d.window().size() == 3);
}

TEST_CASE("detector configuration is validated and a bad one changes nothing") {
  EmergencyDetector d;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const DetectorConfig bad[] = {
      {2, 7, 3, 35.0},     // M < 3: a quadratic needs three points
      {65, 7, 3, 35.0},    // M above the compile-time capacity
      {15, 2, 3, 35.0},    // q > K
      {15, 7, 0, 35.0},    // q = 0
      {15, 101, 3, 35.0},  // K above kMaxHorizon
      {15, 7, 3, nan},     // ULe not finite
  };
  for (const auto& c : bad) {
    CAPTURE(c.window_size, c.horizon_steps, c.confirm_steps, c.ule);
    REQUIRE(d.configure(c) == Status::invalid_argument);
  }
  REQUIRE(d.config().window_size == 15);
  REQUIRE(d.configure({3, 1, 1, 0.0}) == Status::ok);  // the smallest legal detector
  REQUIRE(d.configure({64, 100, 100, 35.0}) == Status::ok);
}

// ---- beyond the paper (issue 28): the running median and the persistence rule ----

static DetectorConfig persistence_config(std::size_t k, std::size_t n, double ule, std::size_t median = 1) {
  DetectorConfig c;
  c.rule = erm::detection::DetectionRule::persistence;
  c.persistence_count = k;
  c.persistence_window = n;
  c.ule = ule;
  c.median_window = median;
  return c;
}

TEST_CASE("detector: a median of 5 removes a 2-tick spike and keeps a lasting rise, worked by hand") {
  DetectorConfig c;
  c.median_window = 5;
  EmergencyDetector d;
  REQUIRE(d.configure(c) == Status::ok);
  // 10 10 10 10 50 50 10 10 10 ...: every window of 5 holds at most two 50s, so every median is 10.
  std::vector<double> spike(40, 10.0);
  spike[20] = spike[21] = 50.0;
  for (double e : spike) REQUIRE(d.step(e).ok());
  for (std::size_t i = 0; i < d.window().size(); ++i) REQUIRE(d.window()[i] == 10.0);
  // A rise that lasts: the medians follow it two ticks late (the middle of the last 5).
  d.reset();
  const std::vector<double> rise{10, 10, 10, 10, 10, 20, 30, 40, 50, 60};
  std::vector<double> medians;
  for (double e : rise) {
    REQUIRE(d.step(e).ok());
    if (!d.window().empty()) medians.push_back(d.window().back());
  }
  REQUIRE(medians == std::vector<double>{10, 10, 10, 20, 30, 40});
}

TEST_CASE("detector: the median's window delays readiness by W - 1 ticks") {
  DetectorConfig c;
  c.median_window = 5;
  EmergencyDetector d;
  REQUIRE(d.configure(c) == Status::ok);
  for (int i = 0; i < 15 + 4 - 1; ++i) REQUIRE_FALSE(d.step(30.0).value().ready);
  REQUIRE(d.step(30.0).value().ready);
}

TEST_CASE("detector: a median of 1 is the paper's rule, margin for margin") {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> e(10.0, 60.0);
  EmergencyDetector paper, median1;
  DetectorConfig c;
  c.median_window = 1;
  REQUIRE(paper.configure(DetectorConfig{}) == Status::ok);
  REQUIRE(median1.configure(c) == Status::ok);
  for (int i = 0; i < 2000; ++i) {
    const double x = e(rng);
    REQUIRE(paper.step(x).value().margin == median1.step(x).value().margin);
  }
}

TEST_CASE("detector: persistence fires when k of the last n exceed ULe, worked by hand") {
  // ULe 35; the last three values 34 36 36: two exceed.
  const std::vector<double> series{30, 30, 30, 30, 30, 30, 30, 30, 30, 30, 30, 30, 34, 36, 36};
  struct Case {
    std::size_t k, n;
    bool fires;
    double margin;  // the k-th largest of the last n, minus 35
  };
  const Case cases[] = {
      {3, 3, false, -1.0},  // 34 is the 3rd largest
      {2, 3, true, 1.0},    // 36
      {1, 1, true, 1.0},
      {3, 4, false, -1.0},  // 36 36 34 30: the 3rd largest is 34
      {4, 4, false, -5.0},
  };
  for (const Case& c : cases) {
    EmergencyDetector d;
    REQUIRE(d.configure(persistence_config(c.k, c.n, 35.0)) == Status::ok);
    const auto last = run(d, series);
    CAPTURE(c.k, c.n);
    REQUIRE(last.ready);
    REQUIRE(last.fired == c.fires);
    REQUIRE(last.margin == Approx(c.margin).margin(1e-12));
  }
}

TEST_CASE("detector: persistence agrees with counting the exceedances, on random series") {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> e(20.0, 50.0);
  for (std::size_t n = 1; n <= 15; ++n)
    for (std::size_t k = 1; k <= n; ++k) {
      EmergencyDetector d;
      REQUIRE(d.configure(persistence_config(k, n, 35.0)) == Status::ok);
      std::vector<double> seen;
      for (int i = 0; i < 200; ++i) {
        const double x = e(rng);
        seen.push_back(x);
        const auto r = d.step(x).value();
        if (!r.ready) continue;
        std::size_t over = 0;
        for (std::size_t j = seen.size() - n; j < seen.size(); ++j) over += seen[j] > 35.0 ? 1 : 0;
        CAPTURE(n, k, i);
        REQUIRE(r.fired == (over >= k));
      }
    }
}

TEST_CASE("detector: persistence after a median ignores a 2-tick spike that the paper's rule fires on") {
  std::vector<double> spike(40, 20.0);
  spike[30] = spike[31] = 80.0;
  EmergencyDetector paper, robust;
  REQUIRE(paper.configure({15, 7, 3, 35.0}) == Status::ok);
  REQUIRE(robust.configure(persistence_config(3, 3, 35.0, 5)) == Status::ok);
  bool paper_fired = false, robust_fired = false;
  for (double e : spike) {
    paper_fired = paper.step(e).value().fired || paper_fired;
    robust_fired = robust.step(e).value().fired || robust_fired;
  }
  REQUIRE(paper_fired);
  REQUIRE_FALSE(robust_fired);
}

TEST_CASE("detector configuration beyond the paper is validated") {
  EmergencyDetector d;
  DetectorConfig c;
  c.median_window = 4;  // even: no middle
  REQUIRE(d.configure(c) == Status::invalid_argument);
  c.median_window = 11;  // above kMaxMedianWindow
  REQUIRE(d.configure(c) == Status::invalid_argument);
  REQUIRE(d.configure(persistence_config(0, 3, 35.0)) == Status::invalid_argument);   // k = 0
  REQUIRE(d.configure(persistence_config(4, 3, 35.0)) == Status::invalid_argument);   // k > n
  REQUIRE(d.configure(persistence_config(3, 16, 35.0)) == Status::invalid_argument);  // n > M
  REQUIRE(d.config().median_window == 1);
  REQUIRE(d.configure(persistence_config(15, 15, 35.0, 9)) == Status::ok);
}

TEST_CASE("detector steps beyond the paper allocate nothing") {
  EmergencyDetector d;
  REQUIRE(d.configure(persistence_config(6, 10, 35.0, 9)) == Status::ok);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> e(20.0, 50.0);
  std::vector<double> errors(10000);
  for (double& x : errors) x = e(rng);
  volatile double sink = 0.0;
  erm::test::AllocationScope scope;
  for (double x : errors) sink = sink + d.step(x).value().margin;
  REQUIRE(scope.allocations() == 0);
}

TEST_CASE("detector steps allocate nothing") {
  EmergencyDetector d;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> e(20.0, 50.0);
  std::vector<double> errors(10000);
  for (double& x : errors) x = e(rng);
  volatile double sink = 0.0;  // keeps the steps from being optimised away
  erm::test::AllocationScope scope;
  for (double x : errors) sink = sink + d.step(x).value().margin;
  REQUIRE(scope.allocations() == 0);
}

// METHOD.md D1: e_t is the summed squared error over the 12,288 values, each on [0, 1].
TEST_CASE("reconstruction error is the summed squared error on [0, 1] (D1), worked by hand") {
  std::array<std::uint8_t, 12288> input{};
  std::array<float, 12288> recon{};
  std::array<std::uint8_t, 12288> recon8{};
  input.fill(255);
  REQUIRE(erm::detection::reconstruction_error(input, recon).value() == 12288.0);  // all-black guess

  // Every fourth value off by 51 grey levels (0.2 on [0, 1]), the rest exact:
  // e_t = 3072 values x 0.2^2 = 122.88. On the first campaign's scale (mean squared error on
  // 0-255) the same frame is 51^2 / 4 = 650.25, and 122.88 x 65025 / 12288 = 650.25.
  for (std::size_t k = 0; k < input.size(); ++k) {
    input[k] = static_cast<std::uint8_t>(k % 200);
    recon8[k] = static_cast<std::uint8_t>(input[k] + (k % 4 == 0 ? 51 : 0));
    recon[k] = static_cast<float>(recon8[k]) / 255.0f;
  }
  const double e = erm::detection::reconstruction_error(input, recon8).value();
  REQUIRE(e == Approx(122.88).epsilon(1e-14));
  REQUIRE(e * erm::detection::kMse255PerErrorUnit == Approx(650.25).epsilon(1e-14));
  // float32 rounding of v/255 costs at most ~2^-24 per value.
  REQUIRE(erm::detection::reconstruction_error(input, recon).value() == Approx(122.88).margin(1e-4));
}

TEST_CASE("reconstruction error refuses mismatched, empty and non-finite input") {
  std::array<std::uint8_t, 4> in{1, 2, 3, 4};
  std::array<float, 3> short_recon{};
  std::array<float, 4> nan_recon{0.f, std::numeric_limits<float>::quiet_NaN(), 0.f, 0.f};
  REQUIRE(erm::detection::reconstruction_error(in, short_recon).status() == Status::size_mismatch);
  REQUIRE(erm::detection::reconstruction_error(std::span<const std::uint8_t>{},
                                               std::span<const float>{})
              .status() == Status::empty);
  REQUIRE(erm::detection::reconstruction_error(in, nan_recon).status() == Status::not_finite);
}
