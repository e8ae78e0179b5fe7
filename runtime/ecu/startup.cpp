#include "runtime/ecu/startup.hpp"

#include <cstdio>

#include "algorithms/bo/responder_registry.hpp"
#include "drivers/rt/rt_setup.hpp"

namespace erm::ecu {

void apply_rt_setup(const EcuConfig& config, const char* program) {
  drivers::RtSetupConfig rt;
  rt.lock_memory = config.lock_memory;
  rt.prefault_stack_bytes = config.prefault_stack_kib * 1024;
  rt.fifo_priority = config.fifo_priority;
  rt.cpu = config.cpu;
  for (const auto& entry : drivers::apply_rt_setup(rt)) {
    std::fprintf(stderr, "%s: rt %s: %s", program, drivers::to_string(entry.step), drivers::to_string(entry.outcome));
    if (entry.outcome != drivers::RtOutcome::done)
      std::fprintf(stderr, " (%s); running without it", drivers::error_text(entry));
    std::fputc('\n', stderr);
  }
}

base::Expected<std::unique_ptr<bo::Responder>> make_configured_responder(const EcuConfig& config) {
  bo::ResponderConfig responder_config = config.bo;
  responder_config.response_steps = config.supervisor.response_steps;
  auto responder = bo::make_responder(config.responder, config.responder_seed, responder_config);
  if (!responder)
    return base::Expected<std::unique_ptr<bo::Responder>>::failure("response.responder: cannot make '" + config.responder + "'");
  return responder;
}

}  // namespace erm::ecu
