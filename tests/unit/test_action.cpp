#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "hal/types/action.hpp"
#include "hal/types/image.hpp"

using erm::hal::Action;
using erm::hal::from_actuator_command;
using erm::hal::to_actuator_command;

TEST_CASE("Table D1: longitudinal a1") {
  // 0 full braking, no throttle; 0.25 half braking; 0.5 neither; 0.75 half throttle; 1 full.
  struct Row {
    double a1, throttle, brake;
  };
  const Row rows[] = {{0.0, 0.0, 1.0}, {0.25, 0.0, 0.5}, {0.5, 0.0, 0.0}, {0.75, 0.5, 0.0}, {1.0, 1.0, 0.0}};
  for (const Row& row : rows) {
    const auto c = to_actuator_command({row.a1, 0.5});
    CAPTURE(row.a1);
    REQUIRE(c.throttle == Approx(row.throttle).margin(1e-15));
    REQUIRE(c.brake == Approx(row.brake).margin(1e-15));
  }
}

TEST_CASE("Table D1: steering a2") {
  REQUIRE(to_actuator_command({0.5, 0.0}).steering == -1.0);  // full left
  REQUIRE(to_actuator_command({0.5, 0.25}).steering == -0.5);
  REQUIRE(to_actuator_command({0.5, 0.5}).steering == 0.0);  // straight
  REQUIRE(to_actuator_command({0.5, 0.75}).steering == 0.5);
  REQUIRE(to_actuator_command({0.5, 1.0}).steering == 1.0);  // full right
}

TEST_CASE("actions are clamped, and non-finite components become safe") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const Action clamped = erm::hal::sanitize({1.7, -0.3});
  REQUIRE(clamped.a1 == 1.0);
  REQUIRE(clamped.a2 == 0.0);
  const Action safe = erm::hal::sanitize({nan, inf});
  REQUIRE(safe.a1 == 0.0);  // full brake
  REQUIRE(safe.a2 == 0.5);  // straight
  const auto c = to_actuator_command({nan, nan});
  REQUIRE(c.brake == 1.0);
  REQUIRE(c.throttle == 0.0);
  REQUIRE(c.steering == 0.0);
}

TEST_CASE("actuator command converts back to the same action") {
  for (int i = 0; i <= 100; ++i) {
    for (int j = 0; j <= 100; j += 10) {
      const Action a{i / 100.0, j / 100.0};
      const Action back = from_actuator_command(to_actuator_command(a));
      CAPTURE(a.a1, a.a2);
      REQUIRE(back.a1 == Approx(a.a1).margin(1e-12));
      REQUIRE(back.a2 == Approx(a.a2).margin(1e-12));
    }
  }
}

TEST_CASE("brake wins over throttle when both are commanded") {
  const Action a = from_actuator_command({0.8, 0.5, 0.0});
  REQUIRE(a.a1 == 0.25);
}

TEST_CASE("Image is 64x64x3 HWC") {
  erm::hal::Image image;
  REQUIRE(image.pixels.size() == 12288);
  image.at(1, 2, 0) = 200;
  REQUIRE(image.pixels[(1 * 64 + 2) * 3 + 0] == 200);
  REQUIRE(erm::hal::Image::index(63, 63, 2) == 12287);
}
