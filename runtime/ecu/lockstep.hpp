#pragma once
// Lockstep across two processes: erm-ecu and a simulated vehicle in another process
// (erm-sim serve), on a CAN bus and the shared-memory camera, as deterministic as the in-process
// run and as fast as both CPUs allow. The handshake, per tick k:
//
//   vehicle  publishes camera frame k (sequence k, capture time t_k on the simulation's time
//            line), then sends PolicyCommand, TestTrigger and VehicleStatus, the last one last;
//            waits for the ActuatorCommand whose frame echo is k mod 256 and applies only that
//            (sim/plant/vehicle_plant.hpp); then steps its physics and starts tick k + 1.
//   erm      collects bus frames until the VehicleStatus (the tick's last message) is in, takes
//            camera frame k (published before the messages, so it is there), sets its clock to
//            t_k and runs the node's tick: the node reads the collected frames, stamped t_k, and
//            frame k, and sends the ActuatorCommand echoing k.
//
// So each tick of the node sees exactly what the in-process run's tick sees at the same instant
// (there the loopback bus stamps every frame with the tick's time): same ticks, decisions and
// outcome. Nothing in the handshake waits: poll() says whether the tick is ready, and the caller
// waits on the bus as it likes (erm-ecu: poll(2) on the socket; a test: the other node's turn).
//
// LockstepPorts sits between the node and its real ports: the node is built on bus(), camera()
// and clock(), which pass sends through and hand over what poll() collected.

#include <cstdint>

#include "drivers/clock/simulated_clock.hpp"
#include "hal/base/ring_buffer.hpp"
#include "hal/ports/camera_source.hpp"
#include "hal/ports/can_port.hpp"
#include "hal/types/image.hpp"

namespace erm::ecu {

enum class LockstepPoll : std::uint8_t {
  waiting,  // the tick's messages are not all in yet
  ready,    // run the node's tick now
};

struct LockstepCounters {
  std::uint64_t ticks_ready = 0;
  std::uint64_t frames_missing = 0;  // ready without a new camera frame (the clock moved one period)
  std::uint64_t frames_dropped = 0;  // bus frames lost because more than kCapacity came in one tick
};

class LockstepPorts {
 public:
  static constexpr std::size_t kCapacity = 64;  // bus frames collected per tick

  // `bus` and `camera` are the real ports (SocketCAN and the shared-memory camera, or a test's).
  LockstepPorts(hal::CanPort& bus, hal::CameraSource& camera) noexcept;
  LockstepPorts(const LockstepPorts&) = delete;
  LockstepPorts& operator=(const LockstepPorts&) = delete;

  // The node's ports and clock.
  hal::CanPort& bus() noexcept { return bus_; }
  hal::CameraSource& camera() noexcept { return camera_; }
  const hal::Clock& clock() const noexcept { return clock_; }

  // Collects the bus's frames up to the tick's VehicleStatus (at most kCapacity + 1 reads).
  // When it is in: takes the camera's newest frame, moves the clock to its capture time (one
  // period on, without a new frame) and returns ready; the node's tick must follow.
  LockstepPoll poll() noexcept;

  const LockstepCounters& counters() const noexcept { return counters_; }

 private:
  class Bus final : public hal::CanPort {
   public:
    explicit Bus(LockstepPorts& ports) noexcept : ports_(ports) {}
    base::Status try_send(const hal::CanFrame& frame) noexcept override { return ports_.real_bus_.try_send(frame); }
    base::Status try_receive(hal::CanFrame& out) noexcept override;
    hal::CanErrorState error_state() const noexcept override { return ports_.real_bus_.error_state(); }

   private:
    LockstepPorts& ports_;
  };
  class Camera final : public hal::CameraSource {
   public:
    explicit Camera(LockstepPorts& ports) noexcept : ports_(ports) {}
    base::Status try_read_latest(hal::Image& out) noexcept override;

   private:
    LockstepPorts& ports_;
  };

  hal::CanPort& real_bus_;
  hal::CameraSource& real_camera_;
  Bus bus_{*this};
  Camera camera_{*this};
  drivers::SimulatedClock clock_;
  base::RingBuffer<hal::CanFrame, kCapacity> collected_;
  hal::Image frame_{};
  base::Status camera_status_ = base::Status::empty;  // the tick's camera answer, for the node once
  bool started_ = false;                              // a frame has set the clock
  LockstepCounters counters_{};
};

}  // namespace erm::ecu
