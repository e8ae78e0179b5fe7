#pragma once
// The paper's two tests (METHOD.md section 7), named: which test a run belongs to is said, not
// inferred from a speed.
//   Test 1  20 km/h, the detector's trigger starts the response
//   Test 2  30 km/h, the test bench's manual trigger at the scenario's distance (D5)

#include <cstdint>
#include <optional>

namespace erm::sim {

enum class PaperTest : std::uint8_t { test1,
                                      test2 };

constexpr double target_speed_kmh(PaperTest test) noexcept { return test == PaperTest::test1 ? 20.0 : 30.0; }
constexpr bool manual_trigger(PaperTest test) noexcept { return test == PaperTest::test2; }
constexpr const char* to_string(PaperTest test) noexcept { return test == PaperTest::test1 ? "test1" : "test2"; }

// The command lines' --speed 20|30; nullopt for any other speed.
constexpr std::optional<PaperTest> test_at_speed_kmh(double speed_kmh) noexcept {
  if (speed_kmh == 20.0) return PaperTest::test1;
  if (speed_kmh == 30.0) return PaperTest::test2;
  return std::nullopt;
}

}  // namespace erm::sim
