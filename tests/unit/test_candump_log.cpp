// The candump log (drivers/can_log): lines exactly as `candump -L` writes them, every frame that
// passed the logged port written in order once the log closes, and recording on the tick path
// without a heap allocation. Issue 29: written to NAME.partial and renamed, every write checked,
// an old log untouched by a failed run, a kept .partial and a planted link left alone.

#include <catch2/catch.hpp>

#include <sys/resource.h>
#include <sys/wait.h>

#include <chrono>
#include <csignal>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

#include "drivers/can_log/candump_log.hpp"
#include "drivers/can_loopback/loopback_can_bus.hpp"
#include "drivers/clock/simulated_clock.hpp"
#include "tests/support/alloc_counter.hpp"

using namespace erm;

namespace {

hal::CanFrame frame(std::uint32_t id, std::initializer_list<std::uint8_t> bytes) {
  hal::CanFrame f;
  f.id = id;
  f.length = static_cast<std::uint8_t>(bytes.size());
  std::size_t i = 0;
  for (const std::uint8_t b : bytes) f.data[i++] = b;
  return f;
}

std::string line(hal::TimePoint t, std::string_view iface, const hal::CanFrame& f) {
  char out[drivers::kCandumpLineMax];
  const std::size_t n = drivers::format_candump_line(out, t, iface, f);
  REQUIRE(out[n] == '\0');
  return out;
}

std::vector<std::string> lines_of(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

hal::TimePoint at_ms(long long ms) { return hal::TimePoint{std::chrono::milliseconds(ms)}; }

}  // namespace

TEST_CASE("candump lines: time, interface, ID and data as candump -L writes them") {
  // Examples checked against can-utils' lib.c (sprint_canframe): 3 hex digits for a standard
  // ID, 8 for an extended one, upper case; FD frames as ID##<flags><data>.
  CHECK(line(at_ms(1500), "vcan0", frame(0x120, {0x00, 0x80, 0xFF, 0x7F, 0x05, 0x7A, 0x0C, 0x4F})) ==
        "(0000000001.500000) vcan0 120#0080FF7F057A0C4F");
  hal::CanFrame extended = frame(0x1ABCDE, {0xDE, 0xAD});
  extended.extended_id = true;
  CHECK(line(at_ms(0), "can0", extended) == "(0000000000.000000) can0 001ABCDE#DEAD");
  CHECK(line(hal::TimePoint{std::chrono::nanoseconds(1'712'345'678'123'456'789)}, "vcan0", frame(0x7, {})) ==
        "(1712345678.123456) vcan0 007#");
  hal::CanFrame fd = frame(0x130, {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12});
  fd.fd = true;
  fd.bit_rate_switch = true;
  CHECK(line(at_ms(50), "vcan0", fd) == "(0000000000.050000) vcan0 130##10102030405060708090A0B0C");
  // The longest line fits; a long interface name is cut, never overflows.
  hal::CanFrame longest;
  longest.id = 0x1FFFFFFF;
  longest.extended_id = longest.fd = true;
  longest.length = 64;
  const std::string l = line(hal::TimePoint{std::chrono::nanoseconds(9'000'000'000'000'000'000)}, "an-interface-name-too-long", longest);
  CHECK(l.size() == 20 + 15 + 1 + 8 + 3 + 128);  // "(10.6) ", the name cut to 15, " ", ID, "##1", data
  CHECK(l.find("an-interface-na ") != std::string::npos);
}

TEST_CASE("the logged port records what was sent and received, in order, and the log keeps all of it") {
  const std::string path = "/tmp/erm-test-candump-" + std::to_string(::getpid()) + ".log";
  drivers::SimulatedClock clock(at_ms(2000));
  drivers::LoopbackCanBus bus(clock);
  {
    auto log = drivers::CandumpLog::open(path, "vcan0");
    REQUIRE(log.ok());
    drivers::LoggedCanPort port(bus.node_a(), clock, *log.value());
    REQUIRE(port.try_send(frame(0x120, {1, 2, 3})) == base::Status::ok);
    clock.advance(std::chrono::milliseconds(50));
    REQUIRE(bus.node_b().try_send(frame(0x110, {4, 5})) == base::Status::ok);  // stamped 2.05 s by the bus
    clock.advance(std::chrono::milliseconds(1));
    hal::CanFrame got;
    REQUIRE(port.try_receive(got) == base::Status::ok);
    REQUIRE(port.try_receive(got) == base::Status::empty);  // nothing is logged for nothing
    hal::CanFrame invalid = frame(0x800, {});               // not a standard ID: refused, not logged
    REQUIRE(port.try_send(invalid) != base::Status::ok);
    CHECK(log.value()->recorded() == 2);
  }  // closing writes everything recorded
  const auto lines = lines_of(path);
  REQUIRE(lines.size() == 2);
  CHECK(lines[0] == "(0000000002.000000) vcan0 120#010203");
  CHECK(lines[1] == "(0000000002.050000) vcan0 110#0405");

  // ReceiveStamp::clock: the node's time when it took the frame (a simulator in lockstep).
  {
    auto log = drivers::CandumpLog::open(path, "vcan0");
    REQUIRE(log.ok());
    drivers::LoggedCanPort port(bus.node_a(), clock, *log.value(), drivers::ReceiveStamp::clock);
    REQUIRE(bus.node_b().try_send(frame(0x110, {6})) == base::Status::ok);
    clock.advance(std::chrono::milliseconds(9));
    hal::CanFrame got;
    REQUIRE(port.try_receive(got) == base::Status::ok);
  }
  const auto stamped = lines_of(path);
  REQUIRE(stamped.size() == 1);
  CHECK(stamped[0] == "(0000000002.060000) vcan0 110#06");
  ::unlink(path.c_str());
}

TEST_CASE("a log that cannot be created says so in one line") {
  auto log = drivers::CandumpLog::open("/nonexistent-dir/x.log", "vcan0");
  REQUIRE_FALSE(log.ok());
  CHECK(log.error() == "--log '/nonexistent-dir/x.log': No such file or directory");
}

TEST_CASE("recording allocates nothing; a full queue drops and counts, never blocks") {
  const std::string path = "/tmp/erm-test-candump-alloc-" + std::to_string(::getpid()) + ".log";
  auto log = drivers::CandumpLog::open(path, "vcan0");
  REQUIRE(log.ok());
  drivers::CandumpLog& l = *log.value();
  const hal::CanFrame f = frame(0x140, {1, 2, 3, 4, 5, 6, 7, 8});
  l.record(at_ms(0), f);
  while (l.written() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(5));  // the writer's buffers exist

  erm::test::AllocationScope scope;
  for (int i = 0; i < 1000; ++i) l.record(at_ms(i), f);
  CHECK(scope.allocations() == 0);
  {  // positive control: the same scope sees an allocation
    erm::test::AllocationScope control;
    delete static_cast<int*>(erm::test::opaque(new int(1)));
    CHECK(control.allocations() == 1);
  }
  // More than the queue holds at once: some are dropped (counted), and record() returned each time.
  for (std::size_t i = 0; i < 3 * drivers::CandumpLog::kQueueFrames; ++i) l.record(at_ms(0), f);
  const std::uint64_t dropped = l.dropped(), recorded = l.recorded();
  CHECK(dropped + recorded == 1 + 1000 + 3 * drivers::CandumpLog::kQueueFrames);
  CHECK(dropped > 0);
  log = drivers::CandumpLog::open("/dev/null", "x");  // closes the first: everything recorded is written
  CHECK(lines_of(path).size() == recorded);
  ::unlink(path.c_str());
}

TEST_CASE("the log goes to NAME.partial and is renamed at the end; an old log survives a failed run") {
  const std::string path = "/tmp/erm-test-candump-partial-" + std::to_string(::getpid()) + ".log";
  std::ofstream(path) << "a good old log\n";
  {
    auto log = drivers::CandumpLog::open(path, "vcan0");
    REQUIRE(log.ok());
    log.value()->record(at_ms(0), frame(0x120, {1}));
    CHECK(lines_of(path) == std::vector<std::string>{"a good old log"});  // untouched while the run goes on
    CHECK(::access((path + ".partial").c_str(), F_OK) == 0);
    CHECK(log.value()->finish().empty());
    CHECK(log.value()->written() == 1);
  }
  CHECK(lines_of(path) == std::vector<std::string>{"(0000000000.000000) vcan0 120#01"});
  CHECK(::access((path + ".partial").c_str(), F_OK) != 0);

  // A write that fails (a file-size limit, as a full disk would): finish() names the log, the
  // lines written and the reason; the old log stays, the partial file goes. In a child: the limit
  // is the process's.
  std::ofstream(path) << "a good old log\n";
  const pid_t child = ::fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    std::signal(SIGXFSZ, SIG_IGN);
    const rlimit limit{4096, 4096};
    if (::setrlimit(RLIMIT_FSIZE, &limit) != 0) ::_exit(10);
    auto log = drivers::CandumpLog::open(path, "vcan0");
    if (!log.ok()) ::_exit(11);
    for (int i = 0; i < 1000; ++i) log.value()->record(at_ms(i), frame(0x120, {1, 2, 3, 4, 5, 6, 7, 8}));
    const std::string problem = log.value()->finish();
    const bool named = problem.rfind("--log '" + path + "': write failed after ", 0) == 0 && problem.find("File too large") != std::string::npos;
    const bool counted = log.value()->written() > 0 && log.value()->written() < 1000 &&
                         log.value()->written() + log.value()->unwritten() == 1000;
    ::_exit(named && counted ? 0 : 12);
  }
  int status = 0;
  REQUIRE(::waitpid(child, &status, 0) == child);
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 0);
  CHECK(lines_of(path) == std::vector<std::string>{"a good old log"});
  CHECK(::access((path + ".partial").c_str(), F_OK) != 0);
  ::unlink(path.c_str());
}

TEST_CASE("a kept NAME.partial, or a link planted there, is left alone: the log takes the next free name") {
  const std::string path = "/tmp/erm-test-candump-kept-" + std::to_string(::getpid()) + ".log";
  const std::string victim = path + ".victim";
  std::ofstream(path + ".partial") << "a killed run's record\n";
  std::ofstream(victim) << "keep\n";
  REQUIRE(::symlink(victim.c_str(), (path + ".partial.1").c_str()) == 0);
  {
    auto log = drivers::CandumpLog::open(path, "vcan0");
    REQUIRE(log.ok());
    log.value()->record(at_ms(0), frame(0x110, {2}));
    CHECK(log.value()->finish().empty());
  }
  CHECK(lines_of(path) == std::vector<std::string>{"(0000000000.000000) vcan0 110#02"});
  CHECK(lines_of(path + ".partial") == std::vector<std::string>{"a killed run's record"});
  CHECK(lines_of(victim) == std::vector<std::string>{"keep"});
  CHECK(::access((path + ".partial.2").c_str(), F_OK) != 0);  // it was the one used, and renamed
  for (const auto& f : {path, path + ".partial", path + ".partial.1", victim}) ::unlink(f.c_str());
}

TEST_CASE("a log path is checked before anything is opened") {
  CHECK(drivers::CandumpLog::check_path("/tmp/x.log").empty());
  CHECK(drivers::CandumpLog::check_path("/tmp") == "--log '/tmp': a directory");
  CHECK(drivers::CandumpLog::check_path("/nonexistent-dir/x.log") == "--log '/nonexistent-dir/x.log': No such file or directory");
}
