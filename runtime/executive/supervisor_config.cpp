#include "runtime/executive/supervisor_config.hpp"

namespace erm::executive {

const char* validate(const SupervisorConfig& c) noexcept {
  if (detection::validate(c.detector) != base::Status::ok)
    return "detector: need 3 <= window_size <= 64, 1 <= confirm_steps <= horizon_steps <= 100, finite ule";
  if (c.response_steps < 1 || c.response_steps > kMaxResponseSteps) return "response_steps must be in [1, 30]";
  if (c.frame_timeout_ms < 1 || c.frame_timeout_ms > kMaxTimeoutMs) return "frame_timeout_ms must be in [1, 10000]";
  if (c.policy_timeout_ms < 1 || c.policy_timeout_ms > kMaxTimeoutMs) return "policy_timeout_ms must be in [1, 10000]";
  if (c.vehicle_timeout_ms < 1 || c.vehicle_timeout_ms > kMaxTimeoutMs) return "vehicle_timeout_ms must be in [1, 10000]";
  if (const char* problem = validate(c.arming); *problem != '\0') return problem;
  if (c.recovery_ticks < 1 || c.recovery_ticks > kMaxRecoveryTicks) return "recovery_ticks must be in [1, 1000]";
  return "";
}

}  // namespace erm::executive
