#pragma once
// The swerve heuristic: for the whole response, pure pursuit towards the adjacent (oncoming)
// lane's centre at the speed the autopilot holds; afterwards the autopilot steers back. What a
// driver who "just goes around" does, without looking for oncoming traffic (there is none in
// the scenarios). Made by name, "swerve", through sim::responder_registry().

#include "algorithms/bo/responder.hpp"
#include "sim/autopilot/autopilot.hpp"
#include "sim/episode/episode.hpp"

namespace erm::sim {

class SwerveResponder final : public bo::Responder {
 public:
  // Both must outlive the responder.
  SwerveResponder(const Episode& episode, const Autopilot& autopilot) noexcept : episode_(&episode), autopilot_(&autopilot) {}
  const char* name() const noexcept override { return "swerve"; }
  void begin(std::span<const double>) noexcept override {}
  bo::ResponseStep step(double error, hal::Action policy_action) noexcept override;

 private:
  const Episode* episode_;
  const Autopilot* autopilot_;
};

}  // namespace erm::sim
