// Every responder of the simulator's registry (the firmware's and swerve) keeps the contract of
// bo::Responder (tests/contract/responder_contract.hpp); responders broken on purpose show that
// each clause catches what it names.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "algorithms/bo/responder_registry.hpp"
#include "sim/experiment/responder_registry.hpp"
#include "sim/plant/scenario_world.hpp"
#include "sim/scenario/scenario.hpp"
#include "tests/contract/responder_contract.hpp"
#include "tests/support/alloc_counter.hpp"

using erm::bo::ResponderEntry;
using erm::contract::ResponderUnderTest;

namespace {

// The world swerve reads: scenario 1 at its start, never stepped (the contract is about the
// responder, not the drive).
struct World {
  erm::sim::Scenario scenario = erm::sim::load_scenario(std::string(ERM_SCENARIO_DIR) + "/scenario_1.json");
  erm::sim::ScenarioWorld world{scenario, 1, 0, 20.0};
  erm::sim::WorldContext context{world.simulator.episode(), world.autopilot};
};

// Names to test for an entry: its own, or instances of a pattern. A new pattern without
// instances here fails the test, so no entry goes unchecked.
std::vector<std::string> instances(const ResponderEntry& entry) {
  if (entry.matches == nullptr) return {std::string(entry.name)};
  if (entry.name == "hold:A1:A2") return {"hold:0.5:0.5", "hold:0:1"};
  return {};
}

// The clause of that name ("" if kept).
std::string verdict(const ResponderUnderTest& responder, const std::string& clause) {
  for (const auto& c : erm::contract::responder_clauses())
    if (clause == c.name) return c.check(responder);
  FAIL("no clause named " << clause);
  return "";
}

using erm::test::opaque;

// The "none" responder with one defect, each the breach of one clause.
enum class Defect { out_of_range,
                    nan_ok,
                    nan_unsafe_action,
                    seed_ignored,
                    remembers,
                    steered_by_error,
                    allocates };

class BrokenResponder final : public erm::bo::Responder {
 public:
  BrokenResponder(Defect defect, std::uint64_t seed) : defect_(defect), inner_(erm::bo::make_responder("none", seed)) {
    static int made = 0;
    instance_ = made++;
  }
  const char* name() const noexcept override { return "broken"; }
  void begin(std::span<const double> errors_before) noexcept override {
    inner_->begin(errors_before);
    step_ = 0;
    ++responses_;
  }
  erm::bo::ResponseStep step(double error, erm::hal::Action policy) noexcept override {
    ++step_;
    erm::bo::ResponseStep s = inner_->step(error, policy);
    if (!std::isfinite(error)) {
      if (defect_ == Defect::nan_ok) return {s.action, erm::base::Status::ok};                       // as brake and hold did
      if (defect_ == Defect::nan_unsafe_action) return {{0.7, 0.5}, erm::base::Status::not_finite};  // as none did
      return s;
    }
    switch (defect_) {
      case Defect::out_of_range:
        if (step_ == 3) s.action.a1 = 1.25;
        break;
      case Defect::seed_ignored: s.action.a2 = 0.5 + 0.001 * (instance_ % 100); break;
      case Defect::remembers: s.action.a2 = responses_ > 1 ? 0.25 : 0.75; break;
      case Defect::steered_by_error: s.action.a1 = std::fmin(1.0, std::fmax(0.0, error / 100.0)); break;
      case Defect::allocates: delete static_cast<int*>(opaque(new int(1))); break;
      default: break;
    }
    return s;
  }

 private:
  Defect defect_;
  std::unique_ptr<erm::bo::Responder> inner_;
  int instance_ = 0;
  int responses_ = 0;
  std::size_t step_ = 0;
};

ResponderUnderTest broken(Defect defect) {
  return {[=](std::uint64_t seed) { return std::make_unique<BrokenResponder>(defect, seed); }, false};
}

}  // namespace

TEST_CASE("every responder of the simulator's registry keeps the responder contract", "[contract][responder]") {
  const auto world = std::make_unique<World>();
  const erm::bo::ResponderRegistry& registry = erm::sim::responder_registry();
  for (const ResponderEntry& entry : registry.entries()) {
    const std::vector<std::string> names = instances(entry);
    INFO("entry " << entry.name);
    REQUIRE_FALSE(names.empty());  // a pattern this test does not know yet
    for (const std::string& name : names) {
      const ResponderUnderTest responder{
          [&, name](std::uint64_t seed) { return registry.make(name, seed, {}, &world->context); }, entry.reads_error};
      for (const auto& clause : erm::contract::responder_clauses()) {
        INFO(name << ": " << clause.name);
        CHECK(clause.check(responder) == "");
      }
    }
  }
}

TEST_CASE("the simulator's registry is the firmware's and then the responders that need the world",
          "[contract][responder]") {
  const auto firmware = erm::bo::responder_registry().entries();
  const auto simulator = erm::sim::responder_registry().entries();
  REQUIRE(simulator.size() == firmware.size() + 1);
  for (std::size_t k = 0; k < firmware.size(); ++k) CHECK(simulator[k].name == firmware[k].name);
  CHECK(simulator.back().name == "swerve");
  CHECK(erm::bo::responder_registry().find("swerve") == nullptr);  // the firmware cannot drive it
  // Without the world, swerve cannot be made; the firmware's responders need none.
  CHECK(erm::sim::responder_registry().make("swerve", 1) == nullptr);
  CHECK(erm::sim::responder_registry().make("bo", 1) != nullptr);
}

TEST_CASE("each clause of the responder contract catches the breach it names", "[contract][responder]") {
  CHECK(verdict(broken(Defect::out_of_range), "actions in [0, 1]^2, finite errors accepted") != "");
  CHECK(verdict(broken(Defect::nan_ok), "a non-finite error: not_finite and the safe action") != "");
  CHECK(verdict(broken(Defect::nan_unsafe_action), "a non-finite error: not_finite and the safe action") != "");
  CHECK(verdict(broken(Defect::seed_ignored), "the same seed gives the same actions") != "");
  CHECK(verdict(broken(Defect::remembers), "begin() starts afresh") != "");
  CHECK(verdict(broken(Defect::steered_by_error), "steered by e_t exactly as registered") != "");
  ResponderUnderTest claims_to_read = broken(Defect::allocates);
  claims_to_read.reads_error = true;  // "none" is not steered by e_t, whatever it claims
  CHECK(verdict(claims_to_read, "steered by e_t exactly as registered") != "");
  CHECK(verdict(broken(Defect::allocates), "a response allocates nothing") != "");
  // And the unbroken responder beneath them keeps every clause.
  const ResponderUnderTest none{[](std::uint64_t seed) { return erm::bo::make_responder("none", seed); }, false};
  for (const auto& clause : erm::contract::responder_clauses()) {
    INFO(clause.name);
    CHECK(clause.check(none) == "");
  }
}
