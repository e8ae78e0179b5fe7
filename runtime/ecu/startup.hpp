#pragma once
// The firmware's start-up steps after its configuration is read and validated, shared by
// erm-ecu (on the vehicle's ports) and erm-sim ecu (the same node beside the simulated
// vehicle). Everything the tick needs is allocated here, nothing per tick.

#include <memory>

#include "algorithms/bo/responder.hpp"
#include "hal/base/expected.hpp"
#include "runtime/ecu/ecu_config.hpp"

namespace erm::ecu {

// The optional real-time set-up (drivers/rt): each step reported on stderr as
// "PROGRAM: rt STEP: OUTCOME", none fatal.
void apply_rt_setup(const EcuConfig& config, const char* program);

// The configured responder (response.responder with its seed and settings), or why not.
base::Expected<std::unique_ptr<bo::Responder>> make_configured_responder(const EcuConfig& config);

}  // namespace erm::ecu
