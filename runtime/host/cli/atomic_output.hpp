#pragma once
// An output file of a host tool, written whole or not at all. The text goes to a temporary
// file beside the target (".NAME.tmp.PID.N", same directory, so the rename stays on one file
// system), and commit() checks the stream, closes it and renames it over the target. Any
// failure -- cannot create, a write error such as a full disk, cannot rename -- is an InputError
// naming the target, the temporary is removed and the old file, if any, is untouched. Destroyed
// without commit() (an exception, an early return) it removes the temporary too.
//
// A target that exists and is not a regular file (/dev/stdout, /dev/null, /dev/full, a FIFO)
// is written in place: renaming over it would replace a device node. Its errors still surface
// at commit(). A symbolic link is followed, so the link stays and its file is replaced. The
// directory must be writable (the temporary is created there); the new file keeps the old one's
// permissions.
//
// A streamed output (Temporary::partial: telemetry written as a run goes) uses "NAME.partial"
// instead, visible beside the target and kept if the process dies before commit(), so a killed
// run leaves what it had recorded; a failed commit() still removes it.
//
// Temporaries are created exclusively and never through a symbolic link (O_EXCL | O_NOFOLLOW,
// and the file then opened checked to be the one created): a name planted beside the target, or
// a .partial kept from a killed run, is left alone and the next free name taken
// ("NAME.partial.1", ...). A hidden temporary is removed when SIGINT, SIGTERM or SIGHUP ends the
// process (where nothing else handles them), and hidden temporaries of processes that are gone
// are swept when the next output of that name is created.
//
// Constructing one is also the early check of an output path (item: fail before a long run):
// open every AtomicOutput up front, write and commit them at the end.

#include <cstdint>
#include <fstream>
#include <ostream>
#include <string>

namespace erm::cli {

namespace detail {
// A filebuf that remembers why its first write failed (errno), so the message can say "No space
// left on device" rather than only that something went wrong.
class ErrnoFilebuf : public std::filebuf {
 public:
  int first_error() const { return first_error_; }
  int fd() { return _M_file.fd(); }  // libstdc++'s: to check which file was opened

 protected:
  int_type overflow(int_type c) override;
  std::streamsize xsputn(const char* s, std::streamsize n) override;
  int sync() override;

 private:
  void note(bool failed);
  int first_error_ = 0;
};
}  // namespace detail

class AtomicOutput : public std::ostream {
 public:
  enum class Temporary : std::uint8_t { hidden,
                                        partial };
  // Throws InputError "PATH: cannot write: REASON" if the temporary file cannot be created.
  explicit AtomicOutput(std::string path, std::ios::openmode mode = std::ios::out,
                        Temporary temporary = Temporary::hidden);
  ~AtomicOutput() override;
  AtomicOutput(const AtomicOutput&) = delete;
  AtomicOutput& operator=(const AtomicOutput&) = delete;

  // Flushes, closes and renames into place; throws InputError "PATH: write failed: REASON".
  // After it (or its failure) the stream takes no more output.
  void commit();

  const std::string& path() const { return path_; }
  const std::string& temp_path() const { return temp_; }  // == path() when written in place

 private:
  void discard() noexcept;

  std::string path_;    // as given, for messages
  std::string target_;  // where the rename goes (a symbolic link resolved)
  std::string temp_;
  detail::ErrnoFilebuf buffer_;
  bool open_ = false;
  bool keep_on_discard_ = false;
  int live_slot_ = -1;  // its slot in the signal handler's list of hidden temporaries
};

// The early check alone: the temporary file is created and removed again. Throws as above.
void check_output_path(const std::string& path);

// A directory for a tool's outputs: created if missing, then checked by creating and removing
// a file in it. Throws InputError "DIR: cannot write: REASON".
void prepare_output_directory(const std::string& dir);

}  // namespace erm::cli
