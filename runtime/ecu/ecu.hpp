#pragma once
// The firmware node: the supervisor wired to its ports. Each tick it takes the newest camera
// frame, drains the CAN bus for the policy's command, the vehicle's status and the test bench's
// trigger (each checked: ID, length, CRC, alive counter), runs the supervisor, and sends the action as an
// actuator command frame. Which camera and which CAN bus (in-process simulator, loopback,
// SocketCAN) is the composition root's choice; this class sees only hal ports.
//
// No heap, no exceptions, bounded work: at most kMaxFramesPerTick received frames are handled
// per tick, the rest wait for the next one (oldest first, so nothing is reordered).

#include <array>
#include <cstdint>

#include "algorithms/bo/responder.hpp"
#include "hal/ports/camera_source.hpp"
#include "hal/ports/can_port.hpp"
#include "hal/ports/clock.hpp"
#include "hal/types/image.hpp"
#include "runtime/codec/alive_counter.hpp"
#include "runtime/codec/messages.hpp"
#include "runtime/executive/fixed_rate_loop.hpp"
#include "runtime/executive/observation_model.hpp"
#include "runtime/executive/supervisor.hpp"

namespace erm::ecu {

// What the node saw on its ports, for telemetry and tests. Counts only grow.
struct PortCounters {
  std::uint64_t frames_received = 0;                                         // camera frames taken from the camera port
  std::uint64_t camera_faults = 0;                                           // ticks on which the camera port reported io_error
  std::uint64_t policy_accepted = 0;                                         // policy commands that passed every check
  std::uint64_t trigger_accepted = 0;                                        // test-trigger messages that passed every check
  std::uint64_t status_accepted = 0;                                         // vehicle-status messages that passed every check
  std::uint64_t rejected_format = 0;                                         // our IDs, but wrong length, flags, CRC or reserved bits:
  std::array<std::uint64_t, codec::kDecodeErrorCount> rejected_by_reason{};  // by codec::DecodeError
  std::uint64_t rejected_counter = 0;                                        // alive counter repeated or out of sequence:
  std::uint64_t counter_repeated = 0;                                        //   the same counter again (a frozen or replaying sender)
  std::uint64_t counter_out_of_sequence = 0;                                 //   a jump of more than 2 (the check re-synchronises on it)
  std::uint64_t id_conflicts = 0;                                            // erm's own IDs (ActuatorCommand, ErmStatus) from another sender
  std::uint64_t counter_gaps = 0;                                            // accepted with frames lost in between
  std::uint64_t foreign_frames = 0;                                          // IDs that are not ours (ignored)
  std::uint64_t bus_faults = 0;                                              // receive or send calls that reported io_error
  std::uint64_t actuator_sent = 0;
  std::uint64_t actuator_send_failed = 0;  // queue full or bus fault: that tick's command is lost
  std::uint64_t status_sent = 0;           // ErmStatus frames
  std::uint64_t status_send_failed = 0;
};

class Ecu final : public executive::PeriodicTask {
 public:
  static constexpr int kMaxFramesPerTick = 32;

  // Everything must outlive the node. `compute_clock` times each tick for the telemetry.
  Ecu(executive::ObservationModel& model, bo::Responder& responder, hal::CameraSource& camera,
      hal::CanPort& bus, const hal::Clock& clock, const hal::Clock* compute_clock = nullptr) noexcept;

  // invalid_argument (nothing changed) unless executive::validate(config) is "".
  base::Status configure(const executive::SupervisorConfig& config) noexcept;

  // One tick at clock.now(): ports in, supervisor, actuator command out.
  // Then ErmStatus, with `deadline_misses` (the loop's count of ticks that ended late).
  executive::TickOutput tick(std::uint64_t deadline_misses = 0) noexcept;
  void run(const executive::TickTiming& timing) noexcept override { (void)tick(timing.deadline_misses); }

  executive::Supervisor& supervisor() noexcept { return supervisor_; }
  const PortCounters& counters() const noexcept { return counters_; }
  // The newest camera frame the node holds (its sequence is echoed in ActuatorCommand), or null.
  const hal::Image* frame() const noexcept { return have_frame_ ? &frame_ : nullptr; }

 private:
  void read_camera() noexcept;
  void read_bus() noexcept;
  void send_actuator_command(const executive::TickOutput& out) noexcept;
  void send_status(const executive::TickOutput& out, std::uint64_t deadline_misses) noexcept;

  executive::Supervisor supervisor_;
  hal::CameraSource& camera_;
  hal::CanPort& bus_;
  const hal::Clock& clock_;

  hal::Image frame_{};
  bool have_frame_ = false;
  hal::Action policy_action_ = hal::kSafeAction;
  hal::TimePoint policy_received_{};  // never received: the epoch, so it is stale at once
  bool manual_trigger_ = false;
  hal::VehicleStatus vehicle_{};
  hal::TimePoint vehicle_received_{};  // never received: the epoch, stale at once
  codec::AliveCounterCheck policy_counter_;
  codec::AliveCounterCheck status_counter_;
  codec::AliveCounterCheck trigger_counter_;
  codec::AliveCounter actuator_counter_;
  codec::AliveCounter erm_status_counter_;
  PortCounters counters_{};
};

}  // namespace erm::ecu
