#include "runtime/host/cli/atomic_output.hpp"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "runtime/host/cli/number_file.hpp"  // InputError

namespace erm::cli {
namespace fs = std::filesystem;

namespace {

// Unique per process and output, so two outputs of one run never share a temporary.
std::string temporary_beside(const fs::path& target) {
  static std::atomic<unsigned> counter{0};
  const std::string name = "." + target.filename().string() + ".tmp." + std::to_string(::getpid()) + "." +
                           std::to_string(counter.fetch_add(1));
  return (target.parent_path() / name).string();
}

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
  temp_ = in_place ? target_ : partial ? target_ + ".partial"
                                       : temporary_beside(target_);
  keep_on_discard_ = partial;

  errno = 0;
  if (!buffer_.open(temp_, mode | std::ios::out | std::ios::trunc)) {
    throw InputError(path_ + ": cannot write: " + reason(errno));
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
    throw InputError(path_ + ": write failed: " + reason(error));
  }
  if (in_place) return;
  std::error_code ec;
  fs::rename(temp_, target_, ec);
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
