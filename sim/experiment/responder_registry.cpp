#include "sim/experiment/responder_registry.hpp"

#include <vector>

#include "sim/experiment/swerve_responder.hpp"

namespace erm::sim {
namespace {

std::unique_ptr<bo::Responder> make_swerve(std::uint64_t, const bo::ResponderConfig&, std::string_view,
                                           const bo::ResponderContext* context) {
  const auto* world = dynamic_cast<const WorldContext*>(context);
  if (world == nullptr) return nullptr;
  return std::make_unique<SwerveResponder>(world->episode, world->autopilot);
}

}  // namespace

const bo::ResponderRegistry& responder_registry() {
  static const std::vector<bo::ResponderEntry> entries = [] {
    const auto firmware = bo::responder_registry().entries();
    std::vector<bo::ResponderEntry> all(firmware.begin(), firmware.end());
    all.push_back({"swerve", "pure pursuit into the adjacent lane at the policy's speed (a heuristic)", false, nullptr,
                   make_swerve, nullptr});
    return all;
  }();
  static const bo::ResponderRegistry registry{entries};
  return registry;
}

}  // namespace erm::sim
