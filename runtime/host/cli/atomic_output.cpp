#include "runtime/host/cli/atomic_output.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "runtime/host/cli/number_file.hpp"  // InputError

namespace erm::cli {
namespace fs = std::filesystem;

namespace {

// ".NAME.tmp.PID.N": unique per process and output, so two outputs of one run never share one.
std::string temporary_beside(const fs::path& target) {
  static std::atomic<unsigned> counter{0};
  const std::string name = "." + target.filename().string() + ".tmp." + std::to_string(::getpid()) + "." +
                           std::to_string(counter.fetch_add(1));
  return (target.parent_path() / name).string();
}

// Removes the hidden temporaries of `target` left by processes that are gone (killed before
// they could): ".NAME.tmp.PID.N" with no process PID.
void sweep_stale_temporaries(const fs::path& target) {
  const std::string prefix = "." + target.filename().string() + ".tmp.";
  std::error_code ec;
  const fs::path dir = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    const std::string rest = name.substr(prefix.size());
    const auto dot = rest.find('.');
    if (dot == std::string::npos || dot == 0 || rest.find_first_not_of("0123456789.") != std::string::npos) continue;
    const long pid = std::strtol(rest.substr(0, dot).c_str(), nullptr, 10);
    if (pid > 0 && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) fs::remove(it->path(), ec);
  }
}

// The hidden temporaries of this process, for the signal handler: fixed slots, no allocation
// in the handler. A slot is claimed with `used` and its path written before `ready` is set.
struct LiveTemporary {
  std::atomic<bool> used{false}, ready{false};
  char path[4096]{};
};
LiveTemporary g_live[64];

extern "C" void remove_temporaries_and_die(int signal) {
  for (LiveTemporary& t : g_live)
    if (t.ready.load()) ::unlink(t.path);
  ::signal(signal, SIG_DFL);
  ::raise(signal);
}

// Where a signal would end the process as it stands (SIG_DFL), it removes the temporaries first;
// a signal the tool handles itself (erm-sim serve's, a test framework's) is left to it.
void install_signal_cleanup() {
  for (const int signal : {SIGINT, SIGTERM, SIGHUP}) {
    struct sigaction current {};
    if (::sigaction(signal, nullptr, &current) != 0 || (current.sa_flags & SA_SIGINFO) != 0 || current.sa_handler != SIG_DFL) continue;
    struct sigaction action {};
    action.sa_handler = remove_temporaries_and_die;
    sigemptyset(&action.sa_mask);
    ::sigaction(signal, &action, nullptr);
  }
}

int register_temporary(const std::string& path) {
  if (path.size() >= sizeof(LiveTemporary::path)) return -1;
  for (int k = 0; k < static_cast<int>(std::size(g_live)); ++k) {
    bool expected = false;
    if (!g_live[k].used.compare_exchange_strong(expected, true)) continue;
    std::memcpy(g_live[k].path, path.c_str(), path.size() + 1);
    g_live[k].ready.store(true);
    return k;
  }
  return -1;  // more than 64 at once: this one is not removed on a signal
}

void unregister_temporary(int slot) {
  if (slot < 0) return;
  g_live[slot].ready.store(false);
  g_live[slot].used.store(false);
}

// Creates `path` exclusively, never through a link: its descriptor, or -1 (errno set).
int create_exclusive(const std::string& path) { return ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666); }

std::string reason(int error) { return error != 0 ? std::strerror(error) : "I/O error"; }

}  // namespace

namespace detail {

void ErrnoFilebuf::note(bool failed) {
  if (failed && first_error_ == 0) first_error_ = errno != 0 ? errno : EIO;
}

ErrnoFilebuf::int_type ErrnoFilebuf::overflow(int_type c) {
  errno = 0;
  const int_type result = std::filebuf::overflow(c);
  note(traits_type::eq_int_type(result, traits_type::eof()) && !traits_type::eq_int_type(c, traits_type::eof()));
  return result;
}

std::streamsize ErrnoFilebuf::xsputn(const char* s, std::streamsize n) {
  errno = 0;
  const std::streamsize written = std::filebuf::xsputn(s, n);
  note(written < n);
  return written;
}

int ErrnoFilebuf::sync() {
  errno = 0;
  const int result = std::filebuf::sync();
  note(result != 0);
  return result;
}

}  // namespace detail

AtomicOutput::AtomicOutput(std::string path, std::ios::openmode mode, Temporary temporary) : std::ostream(nullptr), path_(std::move(path)) {
  if (path_.empty()) throw InputError("output path is empty");
  std::error_code ignored;  // a path that cannot be examined is not_found, and fails at open
  const fs::file_status status = fs::status(path_, ignored);
  const bool exists = fs::exists(status);
  if (exists && fs::is_directory(status)) throw InputError(path_ + ": cannot write: is a directory");
  const bool in_place = exists && !fs::is_regular_file(status);
  target_ = path_;
  if (exists && !in_place && fs::is_symlink(fs::symlink_status(path_, ignored))) {
    std::error_code ec;
    target_ = fs::canonical(path_, ec).string();
    if (ec) throw InputError(path_ + ": cannot write: " + ec.message());
  }
  if (fs::path(target_).filename().empty()) throw InputError(path_ + ": cannot write: not a file name");
  const bool partial = temporary == Temporary::partial;
  keep_on_discard_ = partial;
  if (in_place) {
    temp_ = target_;
    errno = 0;
    if (!buffer_.open(temp_, mode | std::ios::out | std::ios::trunc)) throw InputError(path_ + ": cannot write: " + reason(errno));
  } else {
    if (!partial) {
      sweep_stale_temporaries(target_);
      install_signal_cleanup();
    }
    // The first free name: a kept .partial (a killed run's record) or a planted file is left.
    int created = -1;
    for (int k = 0; created < 0; ++k) {
      temp_ = partial ? target_ + ".partial" + (k == 0 ? std::string() : "." + std::to_string(k)) : temporary_beside(target_);
      created = create_exclusive(temp_);
      if (created < 0 && (errno != EEXIST || k == 99)) throw InputError(path_ + ": cannot write: " + reason(errno));
    }
    struct stat made {
    }, opened{};
    const bool made_ok = ::fstat(created, &made) == 0;
    errno = 0;
    const bool open_ok = buffer_.open(temp_, mode | std::ios::out | std::ios::trunc) != nullptr;
    const int open_error = errno;
    const bool same = made_ok && open_ok && ::fstat(buffer_.fd(), &opened) == 0 && made.st_dev == opened.st_dev && made.st_ino == opened.st_ino;
    ::close(created);
    if (!same) {
      if (open_ok) buffer_.close();
      ::unlink(temp_.c_str());
      throw InputError(path_ + ": cannot write: " + (open_ok ? std::string("the temporary file was replaced while it was opened") : reason(open_error)));
    }
    if (!partial) live_slot_ = register_temporary(temp_);
  }
  open_ = true;
  rdbuf(&buffer_);
  // The new file keeps the old one's permissions, as an overwrite in place would.
  if (exists && !in_place) fs::permissions(temp_, status.permissions(), ignored);
}

AtomicOutput::~AtomicOutput() { discard(); }

void AtomicOutput::discard() noexcept {
  if (!open_) return;
  open_ = false;
  buffer_.close();
  if (temp_ != target_ && !keep_on_discard_) std::remove(temp_.c_str());
  unregister_temporary(live_slot_);
  live_slot_ = -1;
}

void AtomicOutput::commit() {
  if (!open_) throw InputError(path_ + ": write failed: the output was already closed");
  flush();
  const bool written = good();  // any write of the run that failed left badbit
  errno = 0;
  const bool closed = buffer_.close() != nullptr;
  const int error = buffer_.first_error() != 0 ? buffer_.first_error() : errno;
  open_ = false;
  setstate(std::ios::badbit);  // no more output into a closed file
  const bool in_place = temp_ == target_;
  if (!written || !closed) {
    if (!in_place) std::remove(temp_.c_str());
    unregister_temporary(live_slot_);
    live_slot_ = -1;
    throw InputError(path_ + ": write failed: " + reason(error));
  }
  if (in_place) return;
  std::error_code ec;
  fs::rename(temp_, target_, ec);
  unregister_temporary(live_slot_);
  live_slot_ = -1;
  if (ec) {
    std::remove(temp_.c_str());
    throw InputError(path_ + ": cannot rename " + temp_ + " into place: " + ec.message());
  }
}

void check_output_path(const std::string& path) { AtomicOutput probe(path); }

void prepare_output_directory(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError(dir + ": cannot write: " + ec.message());
  if (!fs::is_directory(dir, ec)) throw InputError(dir + ": cannot write: not a directory");
  try {
    check_output_path((fs::path(dir) / ".erm-write-check").string());
  } catch (const InputError&) {
    throw InputError(dir + ": cannot write: cannot create a file in it");
  }
}

}  // namespace erm::cli
