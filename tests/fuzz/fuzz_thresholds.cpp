// libFuzzer target for the thresholds reader (sim/experiment/thresholds.hpp, read_thresholds and
// read_threshold): the file (runtime/models/vae.thresholds.json) says which ULe the detector uses
// per place. Host code: a bad file must throw cli::InputError -- one line, naming the file --
// and nothing else may happen: no other exception, crash, sanitizer report or leak. What it
// returns must be what the header promises: location letters A-Z, each ULe in (0, 12288]
// (detector.ule's range; 0 would mean "unset"); read_threshold agrees with read_thresholds and
// names the missing location as an InputError.
//
// The input: byte 0 picks the key (mod 4: ule, ule_detector, ule_product, and "n", a key that
// is not a ULe) and, in bits 2..6, the location read_threshold asks for ('A' + value mod 27,
// 27 = '?'); the rest is the file, written to a scratch file per run (removed after it).
// Seeds (corpus_thresholds/): runtime/models/vae.thresholds.json and trimmed variants.

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>

#include "runtime/host/cli/number_file.hpp"  // InputError
#include "sim/experiment/thresholds.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

void check_message(const erm::cli::InputError& e, const std::string& path) {
  const std::string what = e.what();
  if (what.find('\n') != std::string::npos) erm::fuzz::fail("an InputError that is not one line", what);
  if (what.compare(0, path.size(), path) != 0) erm::fuzz::fail("an InputError that does not name the file", what);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  static const char* const kKeys[] = {"ule", "ule_detector", erm::sim::kProductUleKey, "n"};
  const std::string key = kKeys[data[0] % 4];
  const unsigned pick = (data[0] >> 2) % 27U;
  const char location = pick == 26 ? '?' : static_cast<char>('A' + pick);
  const erm::fuzz::ScratchFile file("thresholds", ".json", data + 1, size - 1);

  std::map<char, double> all;
  try {
    all = erm::sim::read_thresholds(file.path(), key);
  } catch (const erm::cli::InputError& e) {
    check_message(e, file.path());
    return 0;
  }
  for (const auto& [letter, ule] : all) {
    ERM_FUZZ_CHECK(letter >= 'A' && letter <= 'Z');
    ERM_FUZZ_CHECK(ule > 0.0 && ule <= erm::sim::kMaxUle);
  }
  try {
    const double one = erm::sim::read_threshold(file.path(), location, key);
    ERM_FUZZ_CHECK(all.count(location) == 1 && all.at(location) == one);
  } catch (const erm::cli::InputError& e) {
    check_message(e, file.path());
    ERM_FUZZ_CHECK(all.count(location) == 0);
  }
  return 0;
}
