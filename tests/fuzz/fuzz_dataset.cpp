// libFuzzer target for the dataset reader (sim/dataset/dataset_file.hpp, read_dataset): the
// VAE's training frames, a file of up to 16 GB read whole. Whatever the file, read_dataset
// returns a dataset or throws cli::InputError -- one line, naming the file -- and nothing else
// happens: no other exception, crash, sanitizer report, leak, or an allocation the file's size
// does not back (the frame count is checked against the size before anything is allocated). A
// dataset it returns holds exactly the file's records, and the format is canonical: writing it
// again with DatasetWriter (same seed, same frames in order) gives the same bytes.
//
// The checksums would stop almost every mutation at the header, so the first input byte can
// repair what the rest of the input breaks:
//   bit 0  magic, version and geometry as the format wants;
//   bit 1  the file padded with zeros to a whole number of records, and frame_count set to it;
//   bit 2  records_crc recomputed over the records;
//   bit 3  header_crc recomputed (after the other repairs).
// The rest of the input is the file (header, then records), written to a scratch file per run
// (removed after it; so is the written copy).
// Seeds (corpus_dataset/): files as DatasetWriter writes them (0, 1 and 2 frames, poses and
// speeds of a drive), and one per check (magic, header CRC, version, geometry, size, records CRC).

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <span>
#include <string>
#include <vector>

#include "hal/base/crc32.hpp"
#include "runtime/host/cli/number_file.hpp"  // InputError
#include "sim/dataset/dataset_file.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

using namespace erm;

template <class T>
void put_le(std::vector<std::uint8_t>& b, std::size_t at, T v) {
  for (std::size_t i = 0; i < sizeof v; ++i) b[at + i] = static_cast<std::uint8_t>(static_cast<std::uint64_t>(v) >> (8 * i));
}

std::vector<std::uint8_t> read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::uint8_t mode = data[0];
  std::vector<std::uint8_t> file(data + 1, data + size);
  constexpr std::size_t kHeader = sim::kDatasetHeaderBytes, kRecord = sim::kDatasetRecordBytes;
  if ((mode & 0x0F) != 0 && file.size() < kHeader) file.resize(kHeader, 0);
  if ((mode & 1) != 0) {
    std::memcpy(file.data(), sim::kDatasetMagic, 8);
    put_le(file, 8, sim::kDatasetVersion);
    put_le(file, 12, static_cast<std::uint32_t>(hal::kImageWidth));
    put_le(file, 16, static_cast<std::uint32_t>(hal::kImageHeight));
    put_le(file, 20, static_cast<std::uint32_t>(hal::kImageChannels));
  }
  if ((mode & 2) != 0) {
    const std::size_t frames = (file.size() - kHeader + kRecord - 1) / kRecord;
    file.resize(kHeader + frames * kRecord, 0);
    put_le(file, 24, static_cast<std::uint64_t>(frames));
  }
  if ((mode & 4) != 0) put_le(file, 40, base::crc32_update(0, std::span(file).subspan(kHeader)));
  if ((mode & 8) != 0) put_le(file, 44, base::crc32_update(0, std::span(file).first(44)));

  const fuzz::ScratchFile input("dataset", ".ermds", file.data(), file.size());
  sim::Dataset d;
  try {
    d = sim::read_dataset(input.path());
  } catch (const cli::InputError& e) {
    const std::string what = e.what();
    if (what.find('\n') != std::string::npos) fuzz::fail("an InputError that is not one line", what);
    if (what.compare(0, input.path().size(), input.path()) != 0) fuzz::fail("an InputError that does not name the file", what);
    return 0;
  }
  ERM_FUZZ_CHECK(file.size() == kHeader + d.frames() * kRecord);
  ERM_FUZZ_CHECK(d.pixels.size() == d.frames() * hal::kImageValues);
  for (std::size_t i = 0; i < d.frames(); ++i) {
    const std::uint8_t* record = file.data() + kHeader + i * kRecord;
    ERM_FUZZ_CHECK(std::memcmp(d.frame(i), record, hal::kImageValues) == 0);
    ERM_FUZZ_CHECK(std::memcmp(&d.info[i], record + hal::kImageValues, 16) == 0);  // x, y, yaw, speed: f32 LE (this host)
  }

  // The format is canonical: the writer makes the same file from what was read.
  const fuzz::ScratchFile copy("dataset-copy", ".ermds", nullptr, 0);
  {
    sim::DatasetWriter writer(copy.path(), d.seed);
    hal::Image frame;
    for (std::size_t i = 0; i < d.frames(); ++i) {
      std::memcpy(frame.pixels.data(), d.frame(i), hal::kImageValues);
      writer.add(frame, d.info[i]);
    }
    writer.close();
  }
  ERM_FUZZ_CHECK(read_all(copy.path()) == file);
  return 0;
}
