#include <catch2/catch.hpp>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "drivers/clock/posix_clock.hpp"
#include "drivers/clock/simulated_clock.hpp"
#include "drivers/rt/rt_setup.hpp"
#include "runtime/executive/fixed_rate_loop.hpp"
#include "runtime/executive/supervisor.hpp"
#include "runtime/host/cli/json_value.hpp"
#include "runtime/host/telemetry_io/telemetry_writer.hpp"

using namespace erm;
using namespace erm::executive;
using namespace std::chrono_literals;
using drivers::SimulatedClock;

namespace {

hal::TimePoint at(hal::Duration d) { return hal::TimePoint(d); }

// Records every timing it is given; charges `compute` to the simulated clock on chosen ticks.
class RecordingTask final : public PeriodicTask {
 public:
  explicit RecordingTask(SimulatedClock* clock = nullptr) : clock_(clock) {}
  void run(const TickTiming& timing) noexcept override {
    timings.push_back(timing);  // test code: the vector is reserved up front
    if (clock_ != nullptr && timing.index == overrun_tick) clock_->advance(overrun_compute);
    if (clock_ != nullptr) clock_->advance(compute);
    if (stop_after != 0 && timings.size() == stop_after && loop != nullptr) loop->request_stop();
  }
  std::vector<TickTiming> timings;
  hal::Duration compute{};
  std::uint64_t overrun_tick = std::numeric_limits<std::uint64_t>::max();
  hal::Duration overrun_compute{};
  std::size_t stop_after = 0;
  FixedRateLoop* loop = nullptr;

 private:
  SimulatedClock* clock_;
};

// A clock whose wake-ups come `latency` after the deadline (a busy machine).
class LateClock final : public hal::Clock {
 public:
  hal::TimePoint now() const noexcept override { return now_; }
  void sleep_until(hal::TimePoint deadline) noexcept override {
    if (deadline + latency > now_) now_ = deadline + latency;
  }
  hal::Duration latency = 10ms;

 private:
  hal::TimePoint now_{};
};

}  // namespace

TEST_CASE("simulated clock: jumps to deadlines, never goes back", "[clock]") {
  SimulatedClock clock(at(5s));
  REQUIRE(clock.now() == at(5s));
  clock.sleep_until(at(6s));
  REQUIRE(clock.now() == at(6s));
  clock.sleep_until(at(1s));  // a deadline in the past returns at once
  REQUIRE(clock.now() == at(6s));
  clock.advance(3ms);
  clock.advance(-1s);  // ignored: monotonic
  REQUIRE(clock.now() == at(6s + 3ms));
  REQUIRE(clock.sleeps() == 2);
}

TEST_CASE("fixed-rate loop in lockstep: releases on the 50 ms grid, starting on time", "[loop]") {
  SimulatedClock clock(at(1s));
  RecordingTask task(&clock);
  task.timings.reserve(200);
  task.compute = 7ms;
  FixedRateLoop loop(clock);
  REQUIRE(loop.period() == 50ms);
  loop.start();
  REQUIRE(loop.run(task, 100) == 100);
  REQUIRE(task.timings.size() == 100);
  for (std::size_t k = 0; k < task.timings.size(); ++k) {
    CAPTURE(k);
    const TickTiming& t = task.timings[k];
    REQUIRE(t.index == k);
    REQUIRE(t.release == at(1s) + static_cast<std::int64_t>(k) * 50ms);
    REQUIRE(t.start == t.release);
  }
  REQUIRE(loop.stats().ticks == 100);
  REQUIRE(loop.stats().overruns == 0);
  REQUIRE(loop.stats().missed_periods == 0);
  REQUIRE(loop.stats().last_compute == 7ms);
  REQUIRE(loop.stats().max_compute == 7ms);
  REQUIRE(loop.next_release() == at(1s) + 100 * 50ms);
}

TEST_CASE("fixed-rate loop: an overrun skips to the next period boundary and is counted", "[loop]") {
  SimulatedClock clock;
  RecordingTask task(&clock);
  task.timings.reserve(16);
  task.overrun_tick = 3;
  task.overrun_compute = 120ms;  // ends 120 ms after its release: releases at +50 and +100 are gone
  FixedRateLoop loop(clock);
  loop.start();
  std::vector<TickTiming> returned;
  for (int k = 0; k < 8; ++k) returned.push_back(loop.run_once(task));
  REQUIRE(returned[3].end == at(150ms + 120ms));
  REQUIRE(returned[3].skipped == 2);
  REQUIRE(loop.stats().overruns == 1);
  REQUIRE(loop.stats().missed_periods == 2);
  REQUIRE(loop.stats().max_compute == 120ms);
  // Tick 4 is released at 150 + 150 = 300 ms, still on the grid; the rest follow every 50 ms.
  REQUIRE(task.timings[4].release == at(300ms));
  REQUIRE(task.timings[5].release == at(350ms));
  REQUIRE(task.timings[7].release == at(450ms));
  REQUIRE(returned[4].skipped == 0);
}

TEST_CASE("fixed-rate loop: overrun boundaries", "[loop]") {
  struct Case {
    hal::Duration compute;
    bool overrun;
    std::uint64_t skipped;
    hal::Duration next_release;  // relative to the overrunning tick's release
  };
  for (const Case c : {Case{50ms, false, 0, 50ms}, Case{50ms + 1ns, true, 1, 100ms}, Case{100ms, true, 1, 100ms},
                       Case{100ms + 1ns, true, 2, 150ms}}) {
    CAPTURE(c.compute.count());
    SimulatedClock clock;
    RecordingTask task(&clock);
    task.timings.reserve(4);
    task.overrun_tick = 0;
    task.overrun_compute = c.compute;
    FixedRateLoop loop(clock);
    loop.start();
    const TickTiming t = loop.run_once(task);
    REQUIRE((loop.stats().overruns == 1) == c.overrun);
    REQUIRE(t.skipped == c.skipped);
    REQUIRE(loop.next_release() == t.release + c.next_release);
  }
}

TEST_CASE("fixed-rate loop: a late wake-up starts late but stays on the grid", "[loop]") {
  LateClock clock;
  RecordingTask task;
  task.timings.reserve(4);
  FixedRateLoop loop(clock);
  loop.start_at(at(1s));
  for (int k = 0; k < 3; ++k) (void)loop.run_once(task);
  for (std::size_t k = 0; k < 3; ++k) {
    REQUIRE(task.timings[k].release == at(1s) + static_cast<std::int64_t>(k) * 50ms);
    REQUIRE(task.timings[k].start == task.timings[k].release + 10ms);
  }
  REQUIRE(loop.stats().overruns == 0);
}

TEST_CASE("fixed-rate loop: stop requests, period validation, implicit start", "[loop]") {
  SimulatedClock clock(at(2s));
  RecordingTask task(&clock);
  task.timings.reserve(8);
  FixedRateLoop loop(clock, 20ms);
  task.loop = &loop;
  task.stop_after = 5;
  REQUIRE(loop.run(task, 0) == 5);  // never started: starts at the first tick, now
  REQUIRE(task.timings.front().release == at(2s));
  REQUIRE(task.timings.back().release == at(2s + 80ms));
  REQUIRE(loop.run(task, 0) == 0);  // the request stays until cleared
  loop.clear_stop();
  REQUIRE(loop.run(task, 2) == 2);
  REQUIRE(loop.set_period(0ns) == base::Status::invalid_argument);
  REQUIRE(loop.set_period(-5ms) == base::Status::invalid_argument);
  REQUIRE(loop.period() == 20ms);
  REQUIRE(loop.set_period(10ms) == base::Status::ok);
  REQUIRE(FixedRateLoop(clock, 0ns).period() == FixedRateLoop::kDefaultPeriod);
}

namespace {

class ConstantObservation final : public ObservationModel {
 public:
  base::Result<double> reconstruction_error(const hal::Image&) noexcept override { return next; }
  base::Result<double> next = 20.0;
};

class FixedResponder final : public bo::Responder {
 public:
  const char* name() const noexcept override { return "fixed"; }
  void begin(std::span<const double>) noexcept override {}
  bo::ResponseStep step(double, hal::Action) noexcept override { return {{0.25, 0.75}, base::Status::ok}; }
};

// The executive in lockstep: camera frame and policy command stamped at the tick's start.
class SupervisorTask final : public PeriodicTask {
 public:
  explicit SupervisorTask(Supervisor& supervisor) : supervisor_(supervisor) {}
  void run(const TickTiming& timing) noexcept override {
    ++frame.sequence;
    frame.timestamp = timing.start;
    TickInputs in;
    in.now = timing.start;
    in.frame = &frame;
    in.policy_action = {0.6, 0.5};
    in.policy_timestamp = timing.start;
    in.manual_trigger = timing.index == trigger_tick;
    in.vehicle.speed_mps = 5.56;
    in.vehicle_timestamp = timing.start;
    last = supervisor_.tick(in);
  }
  hal::Image frame;
  std::uint64_t trigger_tick = 20;
  TickOutput last;

 private:
  Supervisor& supervisor_;
};

}  // namespace

TEST_CASE("lockstep: the fixed-rate loop drives the supervisor on the simulated clock", "[loop][supervisor]") {
  SimulatedClock clock(at(10s));
  ConstantObservation model;
  FixedResponder responder;
  auto supervisor = std::make_unique<Supervisor>(model, responder, &clock);
  SupervisorTask task(*supervisor);
  FixedRateLoop loop(clock);
  loop.start();
  REQUIRE(loop.run(task, 100) == 100);
  const auto& ring = supervisor->telemetry();
  REQUIRE(ring.size() == 100);
  for (std::size_t k = 0; k < ring.size(); ++k) {
    REQUIRE(ring[k].now == at(10s) + static_cast<std::int64_t>(k) * 50ms);
    REQUIRE(ring[k].compute_us == 0);  // lockstep: time only moves between ticks
  }
  REQUIRE(ring[9].state == SupervisorState::monitoring);  // default recovery: 10 healthy ticks
  REQUIRE(ring[20].state == SupervisorState::responding);
  REQUIRE(ring[49].response_step == 30);
  REQUIRE(ring[50].state == SupervisorState::monitoring);
  REQUIRE(loop.stats().overruns == 0);
}

TEST_CASE("POSIX clock: monotonic, and sleep_until never returns early", "[clock][posix]") {
  drivers::PosixClock clock;
  hal::TimePoint before = clock.now();
  for (int k = 0; k < 10'000; ++k) {
    const hal::TimePoint t = clock.now();
    REQUIRE(t >= before);
    before = t;
  }
  for (const hal::Duration wait : {1ms, 2ms, 3ms}) {
    const hal::TimePoint deadline = clock.now() + wait;
    clock.sleep_until(deadline);
    REQUIRE(clock.now() >= deadline);
  }
  clock.sleep_until(clock.now() - 1s);       // the past: returns at once (no threshold checked)
  clock.sleep_until(hal::TimePoint{} - 1s);  // before the epoch: the same
}

TEST_CASE("POSIX clock: the fixed-rate loop starts no tick before its release", "[clock][posix][loop]") {
  drivers::PosixClock clock;
  RecordingTask task;
  task.timings.reserve(8);
  FixedRateLoop loop(clock, 5ms);
  loop.start();
  const hal::TimePoint first = loop.next_release();
  REQUIRE(loop.run(task, 6) == 6);
  for (const TickTiming& t : task.timings) {
    REQUIRE(t.start >= t.release);
    REQUIRE((t.release - first) % 5ms == 0ns);  // on the grid even if the machine was busy
  }
}

TEST_CASE("real-time set-up: errors are reported with their errno text, never fatal", "[rt]") {
  drivers::RtSetupConfig config;
  config.cpu = 100'000;         // no such CPU
  config.fifo_priority = 1000;  // outside 1..99
  config.prefault_stack_bytes = 1ull << 40;
  const drivers::RtSetupReport report = drivers::apply_rt_setup(config);
  REQUIRE(report.size() == 3);
  REQUIRE(report[0].step == drivers::RtStep::prefault_stack);
  REQUIRE(report[0].outcome == drivers::RtOutcome::failed);
  REQUIRE(report[0].error_number == E2BIG);
  REQUIRE(report[1].step == drivers::RtStep::fifo_priority);
  REQUIRE(report[1].outcome != drivers::RtOutcome::done);
  REQUIRE(report[2].step == drivers::RtStep::cpu_affinity);
  REQUIRE(report[2].outcome == drivers::RtOutcome::failed);
  REQUIRE(report[2].error_number == EINVAL);
  for (const auto& entry : report) REQUIRE(std::strlen(drivers::error_text(entry)) > 0);

  drivers::RtSetupConfig small;
  small.prefault_stack_bytes = 64 * 1024;
  const auto done = drivers::apply_rt_setup(small);
  REQUIRE(done.size() == 1);
  REQUIRE(done[0].outcome == drivers::RtOutcome::done);
  REQUIRE(std::string(drivers::error_text(done[0])).empty());
  REQUIRE(drivers::apply_rt_setup({}).empty());
  REQUIRE(std::string(drivers::to_string(drivers::RtOutcome::not_permitted)) == "not_permitted");
}

TEST_CASE("real-time set-up: every step, in a child process, reports and returns", "[rt]") {
  // A child, so that whatever succeeds (locked memory, SCHED_FIFO, pinning) dies with it.
  const pid_t child = fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    drivers::RtSetupConfig config;
#if !defined(__SANITIZE_ADDRESS__)
    config.lock_memory = true;  // with ASan's shadow mappings, MCL_FUTURE would lock terabytes
#endif
    config.prefault_stack_bytes = 256 * 1024;
    config.fifo_priority = 10;
    config.cpu = 0;
    const auto report = drivers::apply_rt_setup(config);
    int bad = report.size() == (config.lock_memory ? 4u : 3u) ? 0 : 1;
    for (const auto& e : report)
      if (e.outcome != drivers::RtOutcome::done && (e.error_number == 0 || *drivers::error_text(e) == '\0')) bad = 2;
    _exit(bad);
  }
  int status = 0;
  REQUIRE(waitpid(child, &status, 0) == child);
  REQUIRE(WIFEXITED(status));
  REQUIRE(WEXITSTATUS(status) == 0);
}

TEST_CASE("real-time set-up without privileges: SCHED_FIFO is reported not permitted", "[rt]") {
  const pid_t child = fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    if (geteuid() == 0 && setuid(65534) != 0) _exit(3);  // root drops to nobody: no CAP_SYS_NICE
    drivers::RtSetupConfig config;
    config.fifo_priority = 10;
    const auto report = drivers::apply_rt_setup(config);
    if (report.size() != 1) _exit(1);
    rlimit rtprio{};
    const bool allowed_by_rlimit = getrlimit(RLIMIT_RTPRIO, &rtprio) == 0 && rtprio.rlim_cur >= 10;
    if (report[0].outcome == drivers::RtOutcome::done) _exit(allowed_by_rlimit ? 0 : 4);
    const bool reported = report[0].outcome == drivers::RtOutcome::not_permitted && report[0].error_number == EPERM &&
                          std::string(drivers::error_text(report[0])) == std::strerror(EPERM);
    _exit(reported ? 0 : 2);
  }
  int status = 0;
  REQUIRE(waitpid(child, &status, 0) == child);
  REQUIRE(WIFEXITED(status));
  REQUIRE(WEXITSTATUS(status) == 0);
}

TEST_CASE("telemetry and transitions are written as CSV and JSON", "[telemetry]") {
  ConstantObservation model;
  FixedResponder responder;
  auto supervisor = std::make_unique<Supervisor>(model, responder);
  SupervisorConfig config;
  config.recovery_ticks = 1;
  config.response_steps = 2;
  REQUIRE(supervisor->configure(config) == base::Status::ok);
  hal::Image frame;
  hal::TimePoint now = at(1s);
  const auto tick = [&](bool trigger, bool stale) {
    frame.timestamp = stale ? now - 1s : now;
    ++frame.sequence;
    TickInputs in{now, &frame, {0.6, 0.5}, now, trigger, {5.56, 0.0, 0.0}, now};
    (void)supervisor->tick(in);
    now += 50ms;
  };
  tick(false, false);  // 0: failsafe -> monitoring
  tick(true, false);   // 1: manual trigger, response step 1
  tick(false, false);  // 2: step 2
  tick(false, true);   // 3: stale frame -> failsafe (no e_t)
  tick(false, false);  // 4: recovered

  std::ostringstream csv;
  write_telemetry_csv(csv, supervisor->telemetry());
  std::vector<std::string> lines;
  std::istringstream csv_lines(csv.str());
  for (std::string line; std::getline(csv_lines, line);) lines.push_back(line);
  REQUIRE(lines.size() == 6);
  REQUIRE(lines[0] == "tick,time_ns,state,error,margin,a1,a2,response_step,compute_us,responder_status,flags");
  REQUIRE(lines[1] == "0,1000000000,monitoring,20,0,0.6,0.5,0,0,ok,");
  REQUIRE(lines[2] == "1,1050000000,responding,20,0,0.25,0.75,1,0,ok,manual_trigger");
  REQUIRE(lines[4] == "3,1150000000,failsafe,,0,0,0.5,0,0,ok,frame_stale");

  std::ostringstream json_text;
  {
    cli::JsonWriter json(json_text);
    json.begin_object().key("telemetry");
    write_telemetry_json(json, supervisor->telemetry());
    json.key("transitions");
    write_transitions_json(json, supervisor->transitions());
    json.end_object();
  }
  const cli::JsonValue doc = cli::parse_json(json_text.str(), "telemetry.json");
  const auto& records = doc.find("telemetry")->array();
  REQUIRE(records.size() == 5);
  REQUIRE(records[1].find("state")->string() == "responding");
  REQUIRE(records[1].find("response_step")->number().integer == 1);
  REQUIRE(records[1].find("flags")->array().at(0).string() == "manual_trigger");
  REQUIRE(records[3].find("error")->is_null());
  REQUIRE(records[3].find("a1")->number().value == 0.0);
  const auto& transitions = doc.find("transitions")->array();
  REQUIRE(transitions.size() == 5);  // recovered, trigger, complete, stale, recovered
  REQUIRE(transitions[2].find("reason")->string() == "response_complete");
  REQUIRE(transitions[3].find("reason")->string() == "frame_stale");
  REQUIRE(transitions[3].find("tick")->number().integer == 3);

  std::ostringstream transitions_csv;
  write_transitions_csv(transitions_csv, supervisor->transitions());
  REQUIRE(transitions_csv.str().rfind("tick,from,to,reason\n0,failsafe,monitoring,inputs_recovered\n", 0) == 0);

  std::vector<TickOutput> drained;
  TickOutput r;
  while (supervisor->telemetry().try_pop(r)) drained.push_back(r);
  std::ostringstream drained_csv;
  write_telemetry_csv(drained_csv, drained);
  REQUIRE(drained_csv.str() == csv.str());
  REQUIRE(flag_names(bit(TickFlag::frame_stale) | bit(TickFlag::detector_fired)) == "frame_stale|detector_fired");
}
