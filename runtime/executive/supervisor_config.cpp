#include "runtime/executive/supervisor_config.hpp"

namespace erm::executive {

const char* validate(const SupervisorConfig& c) noexcept {
  if (detection::validate(c.detector) != base::Status::ok)
    return "detector: need 3 <= window_size <= 64, 1 <= confirm_steps <= horizon_steps <= 100, finite ule, odd median_window <= 9, 1 <= persistence_count <= persistence_window <= window_size";
  if (c.signal != DetectorSignal::whole_frame && c.signal != DetectorSignal::corridor) return "signal: whole_frame or corridor";
  if (const char* problem = detection::validate(c.camera); *problem != '\0') return problem;
  if (const char* problem = detection::validate(c.corridor); *problem != '\0') return problem;
  if (c.response_steps < 1 || c.response_steps > kMaxResponseSteps) return "response_steps must be in [1, 30]";
  if (c.frame_timeout_ms < 1 || c.frame_timeout_ms > kMaxTimeoutMs) return "frame_timeout_ms must be in [1, 10000]";
  if (c.policy_timeout_ms < 1 || c.policy_timeout_ms > kMaxTimeoutMs) return "policy_timeout_ms must be in [1, 10000]";
  if (c.vehicle_timeout_ms < 1 || c.vehicle_timeout_ms > kMaxTimeoutMs) return "vehicle_timeout_ms must be in [1, 10000]";
  if (const char* problem = validate(c.arming); *problem != '\0') return problem;
  if (c.recovery_ticks < 1 || c.recovery_ticks > kMaxRecoveryTicks) return "recovery_ticks must be in [1, 1000]";
  return "";
}

void apply_preset(SupervisorConfig& c, DetectorPreset preset) noexcept {
  const double ule = c.detector.ule;
  c.detector = detection::DetectorConfig{};
  c.detector.ule = ule;
  c.signal = DetectorSignal::whole_frame;
  if (preset == DetectorPreset::product) {
    c.signal = DetectorSignal::corridor;
    c.detector.rule = detection::DetectionRule::persistence;
    c.detector.persistence_count = 3;
    c.detector.persistence_window = 3;
  }
}

bool matches_preset(const SupervisorConfig& c, DetectorPreset preset) noexcept {
  SupervisorConfig p = c;
  apply_preset(p, preset);
  const detection::DetectorConfig &a = c.detector, &b = p.detector;
  return c.signal == p.signal && a.window_size == b.window_size && a.horizon_steps == b.horizon_steps &&
         a.confirm_steps == b.confirm_steps && a.median_window == b.median_window && a.rule == b.rule &&
         a.persistence_count == b.persistence_count && a.persistence_window == b.persistence_window;
}

const char* to_string(DetectorPreset preset) noexcept { return preset == DetectorPreset::product ? "product" : "paper"; }

}  // namespace erm::executive
