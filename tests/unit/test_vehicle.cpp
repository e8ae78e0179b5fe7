#include <catch2/catch.hpp>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <string>

#include "hal/types/action.hpp"
#include "sim/vehicle/vehicle_model.hpp"
#include "tests/support/alloc_counter.hpp"

using erm::hal::ActuatorCommand;
using namespace erm::sim;

namespace {

constexpr double kKmh = 1.0 / 3.6;  // m/s per km/h
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

// The ideal model of the analytic checks: no rolling or aerodynamic resistance.
VehicleParams ideal_params() {
  VehicleParams p;
  p.rolling_resistance = 0.0;
  p.drag_area_m2 = 0.0;
  return p;
}

VehicleState cruising(double speed_mps) {
  VehicleState s;
  s.speed_mps = speed_mps;
  return s;
}

// Under a first-order lag from 0 of a full command, the delivered acceleration magnitude is
// A (1 - exp(-t / tau)); integrated once, the speed change is A g(t), g(t) = t - tau (1 - e^{-t/tau}).
double lag_integral(double t, double tau) { return t - tau * (1.0 - std::exp(-t / tau)); }

// The time T with A g(T) = dv (g is increasing): bisection to double precision.
double time_to_change_speed(double dv, double a, double tau) {
  double lo = 0.0, hi = dv / a + tau + 1.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (a * lag_integral(mid, tau) < dv ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// Full braking from v0 with the brake lag tau (brake 0 at t = 0): deceleration A (1 - e^{-t/tau}).
// Integrating twice and using v(T) = 0 at the stop time T gives
//   x(T) = v0^2 / (2A) + v0 tau - (A / 2) (tau (1 - e^{-T/tau}))^2,
// i.e. the lag adds v0 tau - A tau^2 / 2 (up to the e^{-T/tau} term, < 2 % of tau here): the car
// covers v0 tau at first and loses only A tau^2 / 2 of it while the brake builds up.
double stopping_distance(double v0, double a, double tau) {
  const double t_stop = time_to_change_speed(v0, a, tau);
  const double built = tau * (1.0 - std::exp(-t_stop / tau));
  return v0 * v0 / (2.0 * a) + v0 * tau - 0.5 * a * built * built;
}

// Drives with the command until stopped (bounded), returning the distance covered.
double drive_to_stop(const VehicleModel& model, VehicleState s, const ActuatorCommand& c) {
  const double x0 = s.odometer_m;
  for (int tick = 0; tick < 400 && s.speed_mps > 0.0; ++tick) model.step(s, c);
  REQUIRE(s.speed_mps == 0.0);
  return s.odometer_m - x0;
}

// Radius of the circle through three points.
double circumradius(Vec2 a, Vec2 b, Vec2 c) {
  const double ab = norm(b - a), bc = norm(c - b), ca = norm(a - c);
  return ab * bc * ca / (2.0 * std::abs(cross(b - a, c - a)));
}

std::uint64_t bits(double v) { return std::bit_cast<std::uint64_t>(v); }

}  // namespace

TEST_CASE("default parameters are valid; each bad field is named") {
  REQUIRE(std::string(validate(VehicleParams{})) == "");
  struct Case {
    void (*spoil)(VehicleParams&);
    const char* field;
  };
  const Case cases[] = {
      {[](VehicleParams& p) { p.wheelbase_m = 0.0; }, "wheelbase_m"},
      {[](VehicleParams& p) { p.length_m = kNan; }, "length_m"},
      {[](VehicleParams& p) { p.width_m = -1.0; }, "width_m"},
      {[](VehicleParams& p) { p.rear_overhang_m = -0.1; }, "rear_overhang_m"},
      {[](VehicleParams& p) { p.rear_overhang_m = 2.0; }, "rear_overhang_m"},  // 2.8 + 2 > 4.7
      {[](VehicleParams& p) { p.max_steer_angle_rad = 1.5; }, "max_steer_angle_rad"},
      {[](VehicleParams& p) { p.max_steer_rate_radps = 0.0; }, "max_steer_rate_radps"},
      {[](VehicleParams& p) { p.steer_lag_s = -0.1; }, "steer_lag_s"},
      {[](VehicleParams& p) { p.max_accel_mps2 = kNan; }, "max_accel_mps2"},
      {[](VehicleParams& p) { p.max_brake_decel_mps2 = 20.0; }, "max_brake_decel_mps2"},
      {[](VehicleParams& p) { p.throttle_lag_s = kNan; }, "throttle_lag_s"},
      {[](VehicleParams& p) { p.brake_lag_s = -1.0; }, "brake_lag_s"},
      {[](VehicleParams& p) { p.rolling_resistance = -0.01; }, "rolling_resistance"},
      {[](VehicleParams& p) { p.drag_area_m2 = kNan; }, "drag_area_m2"},
      {[](VehicleParams& p) { p.mass_kg = 0.0; }, "mass_kg"},
      {[](VehicleParams& p) { p.physics_substep_s = 0.1; }, "physics_substep_s"},
  };
  for (const Case& c : cases) {
    VehicleParams p;
    c.spoil(p);
    const std::string message = validate(p);
    CAPTURE(c.field, message);
    REQUIRE(message.rfind(c.field, 0) == 0);  // the message starts with the field's name
    REQUIRE(message.find('\n') == std::string::npos);
  }
}

TEST_CASE("full-brake stopping distance: v^2 / (2a) plus the brake-lag term") {
  // Tolerance 1 mm. The lags are advanced exactly; the speed uses the trapezoidal mean of the
  // acceleration over each 5 ms substep, whose error integrates to ~(h^2 / 12) A / tau = 8e-5
  // m/s over the stop, i.e. ~0.1 mm of distance; the final substep stops exactly under its mean
  // deceleration. 1 mm leaves a tenfold margin and is far below anything a scenario resolves.
  const VehicleParams p = ideal_params();
  const VehicleModel model(p);
  const ActuatorCommand full_brake{0.0, 1.0, 0.0};
  for (const double kmh : {20.0, 30.0}) {
    const double v0 = kmh * kKmh;
    const double expected = stopping_distance(v0, p.max_brake_decel_mps2, p.brake_lag_s);
    const double measured = drive_to_stop(model, cruising(v0), full_brake);
    CAPTURE(kmh, expected, measured);
    REQUIRE(measured == Approx(expected).margin(1e-3));
    // The lag term itself, for the record: 20 km/h -> 0.95 m, 30 km/h -> 1.51 m.
    const double no_lag = v0 * v0 / (2.0 * p.max_brake_decel_mps2);
    REQUIRE(measured - no_lag ==
            Approx(v0 * p.brake_lag_s - 0.5 * p.max_brake_decel_mps2 * p.brake_lag_s * p.brake_lag_s)
                .margin(0.01));
  }
  // Rolling and air resistance only help: the default car stops within 3 % shorter.
  const VehicleModel real(VehicleParams{});
  const double ideal_30 = drive_to_stop(model, cruising(30 * kKmh), full_brake);
  const double real_30 = drive_to_stop(real, cruising(30 * kKmh), full_brake);
  REQUIRE(real_30 < ideal_30);
  REQUIRE(real_30 > 0.97 * ideal_30);
}

TEST_CASE("steady-state turn radius is L / tan(delta) at the rear axle") {
  const VehicleParams p = ideal_params();
  const VehicleModel model(p);
  for (const double steering : {-0.5, 1.0, -0.2}) {
    VehicleState s = cruising(5.0);
    const ActuatorCommand command{0.0, 0.0, steering};
    for (int tick = 0; tick < 100; ++tick) model.step(s, command);  // 5 s: the lag has settled
    const double delta = -steering * p.max_steer_angle_rad;         // negative command = left
    REQUIRE(s.steer_angle_rad == Approx(delta).epsilon(1e-12));
    const double expected = p.wheelbase_m / std::tan(std::abs(delta));
    Vec2 points[3];
    for (Vec2& point : points) {
      point = s.pose.position();
      for (int tick = 0; tick < 10; ++tick) model.step(s, command);
    }
    CAPTURE(steering, expected);
    REQUIRE(circumradius(points[0], points[1], points[2]) == Approx(expected).epsilon(1e-9));
    REQUIRE(s.yaw_rate_radps == Approx(5.0 * std::tan(delta) / p.wheelbase_m).epsilon(1e-9));
    // A left command turns left: the centre of the circle lies left of the heading.
    const Vec2 centre = s.pose.to_world({0.0, delta > 0.0 ? expected : -expected});
    REQUIRE(norm(points[0] - centre) == Approx(expected).epsilon(1e-9));
  }
}

TEST_CASE("the steering rate limit holds, from lock to lock") {
  const VehicleParams p;
  const VehicleModel model(p);
  VehicleState s = cruising(5.0);
  const double max_change = p.max_steer_rate_radps * kControlPeriod_s;
  double previous = s.steer_angle_rad;
  double largest_change = 0.0;
  int ticks_to_full_right = -1;
  for (int tick = 0; tick < 200; ++tick) {
    const double steering = tick < 60 ? -1.0 : 1.0;  // full left for 3 s, then full right
    model.step(s, {0.0, 0.0, steering});
    const double change = std::abs(s.steer_angle_rad - previous);
    REQUIRE(change <= max_change * (1.0 + 1e-12));
    REQUIRE(std::abs(s.steer_angle_rad) <= p.max_steer_angle_rad);
    largest_change = std::max(largest_change, change);
    if (ticks_to_full_right < 0 && s.steer_angle_rad <= -p.max_steer_angle_rad * 0.999) {
      ticks_to_full_right = tick - 59;
    }
    previous = s.steer_angle_rad;
  }
  REQUIRE(largest_change == Approx(max_change));  // the limit binds for a full-lock command
  // Lock to lock is at least 2 delta_max / rate = 1.92 s (the lag's tail adds a little).
  REQUIRE(ticks_to_full_right * kControlPeriod_s >= 2.0 * p.max_steer_angle_rad / p.max_steer_rate_radps);
  REQUIRE(ticks_to_full_right * kControlPeriod_s <= 2.0 * p.max_steer_angle_rad / p.max_steer_rate_radps + 0.6);
}

// The sensitivity study's plant: one tick of full lock and full brake delivers all of both; the
// typical car (the control) delivers a fraction of either.
TEST_CASE("instant actuators: full lock and full braking within one tick") {
  const VehicleParams typical = ideal_params();
  const VehicleParams instant = with_instant_actuators(typical);
  REQUIRE(std::string(validate(instant)).empty());
  const auto after_one_tick = [](const VehicleParams& p, const ActuatorCommand& command) {
    VehicleState s = cruising(5.0);
    VehicleModel(p).step(s, command);
    return s;
  };
  const ActuatorCommand full_right{0.0, 0.0, 1.0}, full_brake{0.0, 1.0, 0.0};
  CHECK(std::abs(after_one_tick(instant, full_right).steer_angle_rad) == Approx(instant.max_steer_angle_rad));
  // Full deceleration from the end of the first substep on (its trapezoid averages 0 and full).
  CHECK(after_one_tick(instant, full_brake).speed_mps ==
        Approx(5.0 - instant.max_brake_decel_mps2 * (kControlPeriod_s - 0.5 * instant.physics_substep_s)));
  CHECK(std::abs(after_one_tick(typical, full_right).steer_angle_rad) < 0.1 * typical.max_steer_angle_rad);
  CHECK(after_one_tick(typical, full_brake).speed_mps > 5.0 - 0.5 * typical.max_brake_decel_mps2 * kControlPeriod_s);
}

TEST_CASE("acceleration from rest to 20 km/h") {
  const double target = 20.0 * kKmh;
  const auto time_to_target = [&](const VehicleParams& p) {
    const VehicleModel model(p);
    VehicleState s;
    int substeps = 0;
    while (s.speed_mps < target && substeps < 4000) {
      model.step(s, {1.0, 0.0, 0.0}, p.physics_substep_s);  // one substep per call: 5 ms resolution
      ++substeps;
    }
    return substeps * p.physics_substep_s;
  };
  // Ideal model: the analytic A g(T) = v with the throttle lag; the measured time is the first
  // substep end at or past T, so it lies in [T, T + h] (plus the trapezoid error, ~1e-5 s).
  const VehicleParams ideal = ideal_params();
  const double analytic = time_to_change_speed(target, ideal.max_accel_mps2, ideal.throttle_lag_s);
  const double measured = time_to_target(ideal);
  CAPTURE(analytic, measured);
  REQUIRE(measured >= analytic - 1e-4);
  REQUIRE(measured <= analytic + ideal.physics_substep_s + 1e-4);
  // The default car (with resistances) is a little slower: about 2.2 s, plausible for a mid-size
  // sedan pulling away briskly (0-100 km/h in ~9 s averages 3.1 m/s^2).
  const double real = time_to_target(VehicleParams{});
  CAPTURE(real);
  REQUIRE(real > analytic);
  REQUIRE(real < 1.1 * analytic);
  REQUIRE(real > 1.8);
  REQUIRE(real < 2.8);
}

TEST_CASE("braking stops the car and never reverses it") {
  const VehicleModel model(VehicleParams{});
  VehicleState s = cruising(2.0);
  for (int tick = 0; tick < 40; ++tick) model.step(s, {0.0, 1.0, 0.0});
  REQUIRE(s.speed_mps == 0.0);
  const Pose2 stopped = s.pose;
  for (int tick = 0; tick < 40; ++tick) model.step(s, {0.0, 1.0, -1.0});  // steering at rest
  REQUIRE(s.speed_mps == 0.0);
  REQUIRE(s.accel_mps2 == 0.0);
  REQUIRE(s.pose.x_m == stopped.x_m);
  REQUIRE(s.pose.yaw_rad == stopped.yaw_rad);
  // Coasting: the resistances slow the car, but not below 0, and it does not creep off.
  s = cruising(1.0);
  for (int tick = 0; tick < 400; ++tick) model.step(s, {0.0, 0.0, 0.0});
  REQUIRE(s.speed_mps == 0.0);
}

TEST_CASE("commands are sanitised: brake wins, non-finite means brake and straight") {
  const VehicleModel model(VehicleParams{});
  VehicleState both = cruising(8.0);
  model.step(both, {1.0, 0.5, 0.0});
  REQUIRE(both.speed_mps < 8.0);
  REQUIRE(both.throttle == 0.0);
  VehicleState corrupted = cruising(8.0);
  VehicleState braking = cruising(8.0);
  for (int tick = 0; tick < 10; ++tick) {
    model.step(corrupted, {kNan, kNan, kNan});
    model.step(braking, {0.0, 1.0, 0.0});
  }
  REQUIRE(corrupted.speed_mps == braking.speed_mps);
  REQUIRE(corrupted.steer_angle_rad == 0.0);
  VehicleState unchanged = cruising(8.0);
  model.step(unchanged, {1.0, 0.0, 1.0}, kNan);
  model.step(unchanged, {1.0, 0.0, 1.0}, -0.05);
  REQUIRE(unchanged.pose.x_m == 0.0);
  REQUIRE(unchanged.speed_mps == 8.0);
}

TEST_CASE("footprint from the rear-axle pose") {
  const VehicleParams p;
  const VehicleModel model(p);
  const OrientedBox2 box = model.footprint({0.0, 0.0, 0.0});
  REQUIRE(box.centre.x == Approx(0.5 * p.length_m - p.rear_overhang_m));
  REQUIRE(box.half_length_m == 0.5 * p.length_m);
  REQUIRE(box.half_width_m == 0.5 * p.width_m);
  REQUIRE(box.contains({p.length_m - p.rear_overhang_m - 1e-9, 0.0}));  // front bumper
  REQUIRE_FALSE(box.contains({p.length_m - p.rear_overhang_m + 1e-6, 0.0}));
  REQUIRE(box.contains({-p.rear_overhang_m + 1e-9, 0.0}));  // rear bumper
  const OrientedBox2 north = model.footprint({10.0, 5.0, 1.5707963267948966});
  REQUIRE(north.centre.x == Approx(10.0));
  REQUIRE(north.centre.y == Approx(5.0 + 0.5 * p.length_m - p.rear_overhang_m));
}

TEST_CASE("deterministic and allocation-free") {
  const VehicleModel model(VehicleParams{});
  const auto run = [&](VehicleState& s) {
    std::mt19937 rng(42u);
    const auto unit = [&] { return static_cast<double>(rng()) / 4294967296.0; };
    s = cruising(6.0);
    for (int tick = 0; tick < 2000; ++tick) {
      const double a1 = 0.4 + 0.6 * unit(), a2 = unit();  // mostly driving, some braking
      model.step(s, erm::hal::to_actuator_command({a1, a2}));
    }
  };
  VehicleState first, second;
  erm::test::AllocationScope scope;
  run(first);
  run(second);
  REQUIRE(scope.allocations() == 0);
  REQUIRE(std::memcmp(&first, &second, sizeof(VehicleState)) == 0);
  REQUIRE(bits(first.pose.x_m) == bits(second.pose.x_m));
  REQUIRE(first.odometer_m > 100.0);  // the sequence actually drove somewhere
}
