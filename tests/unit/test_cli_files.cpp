// The host tools' files and messages (issue 18, bad input and faults): outputs written whole or
// not at all (a full disk simulated with a private copy of /dev/full), inputs refused when they
// are directories, devices or too large, and values in messages escaped and cut.

#include <catch2/catch.hpp>

#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>
#include <thread>

#include "runtime/host/cli/atomic_output.hpp"
#include "runtime/host/cli/input_file.hpp"
#include "runtime/host/cli/message_text.hpp"
#include "runtime/host/cli/number_file.hpp"

using namespace erm::cli;
namespace fs = std::filesystem;

namespace {

// A directory of this process's own, removed with everything in it.
struct TempDir {
  TempDir() : path(fs::temp_directory_path() / ("erm_test_cli_files_" + std::to_string(::getpid()))) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  std::string file(const std::string& name) const { return (path / name).string(); }
  std::size_t entries() const { return static_cast<std::size_t>(std::distance(fs::directory_iterator(path), fs::directory_iterator())); }
  fs::path path;
};

std::string content(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void write_file(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

// A disk that is full: a device node like /dev/full (every write fails with ENOSPC), made
// here so that a regression that unlinks or renames over it harms only the copy. Needs root
// (mknod); false where it cannot be made.
bool make_full_device(const std::string& path) { return ::mknod(path.c_str(), S_IFCHR | 0600, makedev(1, 7)) == 0; }

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("AtomicOutput: the file appears whole at commit, through a temporary beside it") {
  const TempDir dir;
  const std::string path = dir.file("report.json");
  write_file(path, "old");
  {
    AtomicOutput out(path);
    out << "new content";
    CHECK(content(path) == "old");  // nothing visible before commit
    CHECK(fs::path(out.temp_path()).parent_path() == dir.path);
    CHECK(fs::path(out.temp_path()).filename().string().rfind(".report.json.tmp.", 0) == 0);
    out.commit();
  }
  CHECK(content(path) == "new content");
  CHECK(dir.entries() == 1);  // the temporary is gone
}

TEST_CASE("AtomicOutput: a failed write leaves the old file and no temporary") {
  const TempDir dir;
  const std::string path = dir.file("t.csv");
  write_file(path, "the good telemetry\n");
  SECTION("a stream error, as a full disk leaves it") {
    AtomicOutput out(path);
    out << "half a";
    out.setstate(std::ios::badbit);
    CHECK(error_of([&] { out.commit(); }).rfind(path + ": write failed", 0) == 0);
  }
  SECTION("destroyed without commit (an exception on the way)") {
    AtomicOutput out(path);
    out << "half a";
  }
  CHECK(content(path) == "the good telemetry\n");
  CHECK(dir.entries() == 1);
}

TEST_CASE("AtomicOutput: a path that cannot be written fails at once, naming it") {
  const TempDir dir;
  const std::string missing = dir.file("no/such/dir/t.csv");
  CHECK(error_of([&] { AtomicOutput out(missing); }) == missing + ": cannot write: No such file or directory");
  CHECK(error_of([&] { check_output_path(missing); }) == missing + ": cannot write: No such file or directory");
  CHECK(error_of([&] { AtomicOutput out(dir.path.string()); }) == dir.path.string() + ": cannot write: is a directory");
  check_output_path(dir.file("fine.json"));
  CHECK(dir.entries() == 0);  // the check leaves nothing behind
}

TEST_CASE("AtomicOutput: a device is written in place and never replaced") {
  const TempDir dir;
  const std::string full = dir.file("full");
  if (!make_full_device(full)) {
    WARN("cannot mknod a copy of /dev/full here (not root?): skipped");
    return;
  }
  const std::string big(1 << 16, 'x');  // more than the stream's buffer
  AtomicOutput out(full);
  CHECK(out.temp_path() == full);
  out << big;
  CHECK(error_of([&] { out.commit(); }) == full + ": write failed: No space left on device");
  struct stat st {};
  REQUIRE(::stat(full.c_str(), &st) == 0);
  CHECK(S_ISCHR(st.st_mode));
  CHECK(dir.entries() == 1);

  AtomicOutput null("/dev/null");
  null << big;
  null.commit();
  REQUIRE(::stat("/dev/null", &st) == 0);
  CHECK(S_ISCHR(st.st_mode));
}

TEST_CASE("AtomicOutput: a symbolic link stays and its file is replaced") {
  const TempDir dir;
  write_file(dir.file("real.txt"), "old");
  fs::create_symlink("real.txt", dir.path / "link.txt");
  AtomicOutput out(dir.file("link.txt"));
  out << "new";
  out.commit();
  CHECK(fs::is_symlink(dir.path / "link.txt"));
  CHECK(content(dir.file("real.txt")) == "new");
}

TEST_CASE("AtomicOutput: a link planted at NAME.partial, or a kept one, is left alone; the next free name is taken") {
  const TempDir dir;
  const std::string path = dir.file("telemetry.csv");
  const std::string victim = dir.file("victim");
  write_file(victim, "keep");
  fs::create_symlink(victim, path + ".partial");
  {
    AtomicOutput out(path, std::ios::out, AtomicOutput::Temporary::partial);
    CHECK(out.temp_path() == path + ".partial.1");
    out << "rows";
    out.commit();
  }
  CHECK(content(victim) == "keep");  // not written through the link
  CHECK(content(path) == "rows");
  CHECK(fs::is_symlink(path + ".partial"));
  // A .partial kept from a killed run: left, its record intact.
  fs::remove(path + ".partial");
  write_file(path + ".partial", "a killed run's rows");
  {
    AtomicOutput out(path, std::ios::out, AtomicOutput::Temporary::partial);
    CHECK(out.temp_path() != path + ".partial");
    out << "new rows";
    out.commit();
  }
  CHECK(content(path + ".partial") == "a killed run's rows");
  CHECK(content(path) == "new rows");
}

TEST_CASE("AtomicOutput: a hidden temporary goes with SIGTERM, and a dead process's is swept") {
  const TempDir dir;
  const std::string path = dir.file("dataset.bin");
  const pid_t child = ::fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    ::signal(SIGTERM, SIG_DFL);  // as in a tool; the test framework handles it otherwise
    AtomicOutput out(path);
    out << "half a dataset";
    out.flush();
    ::raise(SIGTERM);  // as `kill -TERM` would, mid-write
    ::_exit(0);
  }
  int status = 0;
  REQUIRE(::waitpid(child, &status, 0) == child);
  CHECK(WIFSIGNALED(status));
  CHECK(WTERMSIG(status) == SIGTERM);  // still the signal's death, after the clean-up
  CHECK(dir.entries() == 0);
  // One left by a process that is gone (SIGKILL: no handler runs): the next output sweeps it;
  // a live process's is left.
  write_file(dir.file(".dataset.bin.tmp.2147483646.0"), "stale");
  write_file(dir.file(".dataset.bin.tmp." + std::to_string(::getpid()) + ".999"), "live");
  {
    AtomicOutput out(path);
    out << "whole";
    out.commit();
  }
  CHECK_FALSE(fs::exists(dir.file(".dataset.bin.tmp.2147483646.0")));
  CHECK(fs::exists(dir.file(".dataset.bin.tmp." + std::to_string(::getpid()) + ".999")));
  CHECK(content(path) == "whole");
}

TEST_CASE("prepare_output_directory creates the directory and checks it can take a file") {
  const TempDir dir;
  prepare_output_directory(dir.file("a/b"));
  CHECK(fs::is_directory(dir.path / "a" / "b"));
  CHECK(fs::is_empty(dir.path / "a" / "b"));
  write_file(dir.file("plain"), "x");
  CHECK(error_of([&] { prepare_output_directory(dir.file("plain/sub")); }).rfind(dir.file("plain/sub") + ": cannot write", 0) == 0);
}

TEST_CASE("input files: directories, devices and files over the cap are refused by name") {
  const TempDir dir;
  CHECK(error_of([&] { check_input_file(dir.path.string(), 100); }) == dir.path.string() + ": is a directory, not a file");
  CHECK(error_of([&] { check_input_file("/dev/zero", 100); }) == "/dev/zero: not a regular file");
  CHECK(error_of([&] { read_file_text("/dev/zero", 100); }) == "/dev/zero: not a regular file");
  const std::string path = dir.file("big.json");
  write_file(path, std::string(101, ' '));
  CHECK(error_of([&] { read_file_text(path, 100, "a JSON file"); }) == path + ": 101 bytes, over the limit of 100 for a JSON file");
  CHECK(read_file_text(path, 101).size() == 101);
  CHECK(error_of([&] { check_input_file(dir.file("none"), 100); }) == dir.file("none") + ": cannot open file: No such file or directory");
}

TEST_CASE("input files: a FIFO is read up to the cap, not without end") {
  const TempDir dir;
  const std::string fifo = dir.file("pipe");
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  std::signal(SIGPIPE, SIG_IGN);  // the reader stops early: the writer's next write fails instead
  std::thread writer([&] {
    std::ofstream out(fifo, std::ios::binary);
    const std::string chunk(4096, 'z');
    for (int i = 0; i < 64 && out; ++i) out << chunk;  // 256 KiB, over the cap below
  });
  CHECK(error_of([&] { read_file_text(fifo, 10'000); }).rfind(fifo + ": ", 0) == 0);
  writer.join();
}

TEST_CASE("messages: values are escaped and cut, invisible characters shown") {
  CHECK(printable("a\nb\tc\x01") == "a\\nb\\tc\\x01");
  CHECK(printable("\xEF\xBB\xBF"
                  "detector.ule") == "\\u{feff}detector.ule");                 // a byte-order mark
  CHECK(printable("caf\xC3\xA9 \xE2\x9C\x93") == "caf\xC3\xA9 \xE2\x9C\x93");  // visible UTF-8 as is
  CHECK(printable("bad \xFF byte") == "bad \\xff byte");
  CHECK(printable("zero\xE2\x80\x8Bwidth") == "zero\\u{200b}width");
  const std::string long_value(1'000'000, '7');
  CHECK(quote(long_value) == "'" + std::string(80, '7') + "…'");
  CHECK(quote("short") == "'short'");
  CHECK(echo(std::string(80, 'x')) == std::string(80, 'x'));  // exactly 80: not cut
  CHECK(cut_quoted("p: got '" + long_value + "' (see --help)") == "p: got '" + std::string(80, '7') + "…' (see --help)");
  const std::string line = one_line("file: " + std::string(2000, 'y') + "\nsecond line");
  CHECK(line.find('\n') == std::string::npos);
  CHECK(line.size() < 500);
  CHECK(line.substr(line.size() - 3) == "…");
}

TEST_CASE("read_numbers refuses directories, devices, negative values where asked, and echoes little") {
  const TempDir dir;
  CHECK(error_of([&] { read_numbers(dir.path.string()); }) == dir.path.string() + ": is a directory, not a file");
  CHECK(error_of([&] { read_numbers("/dev/zero"); }) == "/dev/zero: not a regular file");
  const std::string path = dir.file("errors.txt");
  write_file(path, "30\n-0.5\n");
  CHECK(read_numbers(path) == std::vector<double>{30.0, -0.5});
  CHECK(error_of([&] { read_numbers(path, "", 0.0); }) == path + ":2: must be >= 0, got '-0.5'");
  write_file(path, "30\n" + std::string(5000, 'x') + "\n");
  CHECK(error_of([&] { read_numbers(path); }) == path + ":2: not a number: '" + std::string(80, 'x') + "…'");
  write_file(path, "30\n" + std::string(kMaxNumberLineBytes + 10, '1') + "\n");
  CHECK(error_of([&] { read_numbers(path); }).rfind(path + ":2: line longer than", 0) == 0);
}

TEST_CASE("read_numbers skips a byte-order mark at the start") {
  const TempDir dir;
  const std::string path = dir.file("bom.csv");
  write_file(path, "\xEF\xBB\xBFtick,error\n1,30.5\n");
  CHECK(read_numbers(path, "error") == std::vector<double>{30.5});
  write_file(path, "\xEF\xBB\xBF"
                   "31\n");
  CHECK(read_numbers(path) == std::vector<double>{31.0});
}
