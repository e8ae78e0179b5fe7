// erm-bench tick: the firmware's whole tick, ecu::Ecu::tick as erm-ecu runs it -- the camera
// frame taken, the bus drained (policy command, vehicle status, test trigger: each checked),
// the supervisor (int8 VAE, detector, GP-UCB responder step, state machine), the actuator
// command and ErmStatus sent. The ports are the in-process ones (frame mailbox, loopback CAN
// bus), so what is measured is the node's own work, not a driver's system calls.
//
// Three figures per tick kind -- step 30 of a response (the heaviest: the GP holds n = 29
// points), every response step, and monitoring (the baseline: VAE + detector only):
//   time: median, p99 and max on this machine (native);
//   --marks: each tick bracketed by markers for the instruction-count plugin under qemu
//            (tests/bench/qemu_insn_plugin.cpp): instructions per tick, deterministic;
//   --stack-paint: the ticks run on a painted stack; its high-water mark, and the same for an
//            empty thread (the baseline), in bytes.
// Target (issue 7): p99 <= 1 ms here; on an ECU, docs/ecu.md.

#include <chrono>
#include <memory>

#include "algorithms/bo/gp_ucb_responder.hpp"
#include "algorithms/int8/int8_vae.hpp"
#include "algorithms/int8/quantizer.hpp"
#include "algorithms/vae/parameters.hpp"
#include "drivers/camera/frame_mailbox.hpp"
#include "drivers/can_loopback/loopback_can_bus.hpp"
#include "drivers/clock/simulated_clock.hpp"
#include "hal/base/split_mix.hpp"
#include "runtime/codec/alive_counter.hpp"
#include "runtime/codec/messages.hpp"
#include "runtime/ecu/ecu.hpp"
#include "runtime/host/cli/args.hpp"
#include "tests/bench/commands.hpp"
#include "tests/bench/instruction_marker.hpp"
#include "tests/bench/painted_stack.hpp"
#include "tests/bench/report.hpp"
#include "tests/support/alloc_counter.hpp"

namespace erm::bench {
namespace {

// The vehicle's side of the bus and the camera: each tick a fresh frame, a policy command, the
// vehicle's status and the test bench's trigger, as the vehicle and the policy ECU send them.
class BenchVehicle {
 public:
  BenchVehicle(drivers::FrameMailbox& camera, hal::CanPort& bus, drivers::SimulatedClock& clock)
      : camera_(camera), bus_(bus), clock_(clock) {}

  void send(std::uint64_t tick, hal::Image& frame, bool trigger, double steer) noexcept {
    const hal::TimePoint now{std::chrono::duration_cast<hal::Duration>(std::chrono::milliseconds(50) * tick)};
    clock_.sleep_until(now);
    frame.timestamp = now;
    frame.sequence = static_cast<std::uint32_t>(tick);
    camera_.publish(frame);
    (void)bus_.try_send(codec::encode(codec::PolicyCommand{{steer, 0.5}}, policy_counter_.next()));
    hal::VehicleStatus status;
    status.speed_mps = 5.56;  // cruising at 20 km/h: the detector stays armed
    (void)bus_.try_send(codec::encode(status, status_counter_.next()));
    (void)bus_.try_send(codec::encode(codec::TestTrigger{trigger}, trigger_counter_.next()));
  }

  void drain() noexcept {  // the actuator command and ErmStatus, read off the bus
    hal::CanFrame frame;
    while (bus_.try_receive(frame) == base::Status::ok) {
    }
  }

 private:
  drivers::FrameMailbox& camera_;
  hal::CanPort& bus_;
  drivers::SimulatedClock& clock_;
  codec::AliveCounter policy_counter_, status_counter_, trigger_counter_;
};

// What the instruction-count plugin records a tick under: state * 256 + response step
// (monitoring 0, responding 256 + step, failsafe 512; toolchain/ecu/ecu_report.py reads it).
std::uint32_t instruction_tag(const executive::TickOutput& out) noexcept {
  return static_cast<std::uint32_t>(out.state) * 256u + out.response_step;
}

struct TickSamples {
  std::vector<double> step30_ms, monitor_ms, response_ms;
  double allocations = 0.0;
  std::uint64_t ticks = 0;
};

}  // namespace

int tick_bench(int argc, const char* const* argv) {
  cli::Args args("erm-bench tick",
                 "Times the firmware node's whole tick (ecu::Ecu::tick: ports, int8 VAE, detector,\n"
                 "GP-UCB responder, messages out): at response step 30 (n = 29 GP points), every\n"
                 "response step, and while monitoring (the baseline).");
  args.option("responses", "N", "responses timed (one n = 29 sample each)", "200")
      .flag("marks", "bracket each tick with the instruction-count plugin's markers (run under qemu-aarch64)")
      .flag("stack-paint", "run the ticks on a painted stack and report its high-water mark")
      .flag("json", "print JSON");
  if (!args.parse(argc, argv, 2)) return 0;
  const auto responses = static_cast<std::size_t>(args.get_int("responses", 2, 1'000'000));
  const bool marks = args.given("marks");

  // A model with PyTorch's initial weights, quantised on a few structured frames: the
  // arithmetic (and so the time) does not depend on what the weights learned.
  std::vector<float> params(vae::kParameterCount);
  vae::initialise_parameters(params, 1);
  std::vector<hal::Image> frames(8);
  base::SplitMix64 rng(3);
  for (auto& f : frames)
    for (std::size_t k = 0; k < hal::kImageValues; ++k) f.pixels[k] = static_cast<std::uint8_t>(96 + (k / 192) % 64 + rng.next() % 32);
  std::vector<const unsigned char*> calibration;
  for (const auto& f : frames) calibration.push_back(f.pixels.data());
  auto model = std::make_unique<int8::Int8Vae>(int8::quantize(params, calibration).model);
  executive::Int8VaeObservation observation(*model);
  auto responder = std::make_unique<bo::GpUcbResponder>();
  drivers::SimulatedClock clock;
  auto bus = std::make_unique<drivers::LoopbackCanBus>(clock);
  auto camera = std::make_unique<drivers::FrameMailbox>();
  auto node = std::make_unique<ecu::Ecu>(observation, *responder, *camera, bus->node_a(), clock);
  executive::SupervisorConfig config;
  config.detector.ule = detection::kUleNeverFires;  // responses by the test bench's trigger only
  config.recovery_ticks = 1;
  (void)node->configure(config);
  BenchVehicle vehicle(*camera, bus->node_b(), clock);

  using Clock = std::chrono::steady_clock;
  TickSamples samples;
  samples.step30_ms.reserve(responses);  // reserved: the allocation count below is the tick's alone
  samples.monitor_ms.reserve(responses);
  samples.response_ms.reserve(30 * responses);
  auto run_tick = [&](bool trigger) {
    vehicle.send(samples.ticks, frames[samples.ticks % frames.size()], trigger, 0.5 + 0.1 * rng.uniform());
    if (marks) instruction_marker(kMarkerBegin, 0);
    const auto start = Clock::now();
    const executive::TickOutput out = node->tick();
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
    if (marks) instruction_marker(kMarkerEnd, instruction_tag(out));
    vehicle.drain();
    ++samples.ticks;
    return std::pair{out, ms};
  };
  auto run_all = [&] {
    for (int k = 0; k < 20; ++k) (void)run_tick(false);  // warm-up; the supervisor leaves its start-up failsafe
    for (std::size_t r = 0; r < responses; ++r) {
      test::AllocationScope scope;
      (void)run_tick(false);  // the trigger must rise: one tick with it low
      for (std::uint16_t step = 1; step <= 30; ++step) {
        const auto [out, ms] = run_tick(true);
        if (out.response_step == 0) break;
        samples.response_ms.push_back(ms);
        if (out.response_step == 30) samples.step30_ms.push_back(ms);
      }
      const auto [out, ms] = run_tick(false);
      if (out.response_step == 0) samples.monitor_ms.push_back(ms);
      samples.allocations += static_cast<double>(scope.allocations());
    }
  };
  constexpr std::size_t kPaintedStackBytes = 1 << 20;
  std::size_t stack_bytes = 0, empty_thread_bytes = 0;
  if (args.given("stack-paint")) {
    auto nothing = [] {};
    empty_thread_bytes = painted_stack_use(nothing, kPaintedStackBytes);
    stack_bytes = painted_stack_use(run_all, kPaintedStackBytes);
  } else {
    run_all();
  }

  const auto s30 = cli::summarize(samples.step30_ms);
  const auto mon = cli::summarize(samples.monitor_ms);
  Report report("tick");
  report.add_timing("tick_ms", s30, "whole tick at response step 30 (n = 29), ms");
  report.add_timing("monitor_tick_ms", mon, "monitoring tick (VAE + detector), ms");
  report.add_timing("response_tick_ms", cli::summarize(samples.response_ms), "every response tick, steps 1..30, ms");
  report.add("responder_share_ms_p50", s30.median - mon.median, "tick_ms_p50 - monitor_tick_ms_p50");
  report.add("allocs_per_tick", samples.allocations / static_cast<double>(samples.ticks), "heap allocations per tick");
  report.add("kernel_int8", static_cast<double>(static_cast<int>(model->isa())), std::string(int8::to_string(model->isa())));
  if (args.given("stack-paint")) {
    report.add("stack_high_water_bytes", static_cast<double>(stack_bytes), "painted stack used by the ticks' thread");
    report.add("stack_empty_thread_bytes", static_cast<double>(empty_thread_bytes),
               "the same for a thread that does nothing (start frames, TLS): the baseline");
    report.add("stack_tick_bytes", static_cast<double>(stack_bytes - empty_thread_bytes), "high-water mark minus the baseline");
  }
  report.add("target_tick_ms_p99", 1.0, "issue target: p99 <= 1 ms");
  report.add("responses", static_cast<double>(responses));
  report.print(args.given("json"));
  return 0;
}

}  // namespace erm::bench
