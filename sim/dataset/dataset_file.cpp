#include "sim/dataset/dataset_file.hpp"

#include <array>
#include <cstring>
#include <span>

#include "hal/base/crc32.hpp"
#include "hal/base/little_endian.hpp"
#include "runtime/host/cli/input_file.hpp"
#include "runtime/host/cli/number_file.hpp"

namespace erm::sim {
namespace {

using Header = std::array<std::uint8_t, kDatasetHeaderBytes>;

// Little-endian fields (hal/base/little_endian.hpp): the file does not depend on the host's byte order.
template <class T>
void put(std::uint8_t* at, T value) {
  base::store_le(value, at);
}
template <class T>
T get(const std::uint8_t* at) {
  return base::load_le<T>(at);
}
void put_float(std::uint8_t* at, float value) { base::store_f32_le(value, at); }
float get_float(const std::uint8_t* at) { return base::load_f32_le(at); }

Header make_header(std::uint64_t frames, std::uint64_t seed, std::uint32_t records_crc) {
  Header h{};
  std::memcpy(h.data(), kDatasetMagic, 8);
  put(&h[8], kDatasetVersion);
  put(&h[12], static_cast<std::uint32_t>(hal::kImageWidth));
  put(&h[16], static_cast<std::uint32_t>(hal::kImageHeight));
  put(&h[20], static_cast<std::uint32_t>(hal::kImageChannels));
  put(&h[24], frames);
  put(&h[32], seed);
  put(&h[40], records_crc);
  put(&h[44], base::crc32_update(0, std::span(h.data(), 44)));
  return h;
}

[[noreturn]] void fail(const std::string& path, const std::string& problem) {
  throw cli::InputError(path + ": " + problem);
}

}  // namespace

DatasetWriter::DatasetWriter(const std::string& path, std::uint64_t seed)
    : path_(path), out_(path, std::ios::binary), seed_(seed) {
  const Header placeholder = make_header(0, seed_, 0);  // rewritten by close()
  out_.write(reinterpret_cast<const char*>(placeholder.data()), static_cast<std::streamsize>(placeholder.size()));
}

void DatasetWriter::add(const hal::Image& frame, const FrameInfo& info) {
  std::array<std::uint8_t, kDatasetRecordBytes> record{};
  std::memcpy(record.data(), frame.pixels.data(), hal::kImageValues);
  std::uint8_t* meta = record.data() + hal::kImageValues;
  put_float(meta, info.x_m);
  put_float(meta + 4, info.y_m);
  put_float(meta + 8, info.yaw_rad);
  put_float(meta + 12, info.speed_mps);
  crc_ = base::crc32_update(crc_, record);
  out_.write(reinterpret_cast<const char*>(record.data()), static_cast<std::streamsize>(record.size()));
  if (!out_) fail(path_, "write failed");
  ++frames_;
}

void DatasetWriter::close() {
  const Header header = make_header(frames_, seed_, crc_);
  out_.seekp(0);
  out_.write(reinterpret_cast<const char*>(header.data()), static_cast<std::streamsize>(header.size()));
  out_.commit();
}

Dataset read_dataset(const std::string& path) {
  const cli::InputFile file = cli::check_input_file(path, cli::kMaxDatasetFileBytes, "a dataset");
  if (!file.regular) fail(path, "not a regular file");
  const std::uint64_t size = file.size;
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open file");
  if (size < kDatasetHeaderBytes) fail(path, "truncated: shorter than the 48-byte header");
  Header h{};
  in.read(reinterpret_cast<char*>(h.data()), static_cast<std::streamsize>(h.size()));
  if (std::memcmp(h.data(), kDatasetMagic, 8) != 0) fail(path, "not an erm dataset (bad magic)");
  if (get<std::uint32_t>(&h[44]) != base::crc32_update(0, std::span(h.data(), 44))) fail(path, "header checksum mismatch");
  if (get<std::uint32_t>(&h[8]) != kDatasetVersion) fail(path, "unsupported version " + std::to_string(get<std::uint32_t>(&h[8])));
  if (get<std::uint32_t>(&h[12]) != hal::kImageWidth || get<std::uint32_t>(&h[16]) != hal::kImageHeight ||
      get<std::uint32_t>(&h[20]) != hal::kImageChannels) {
    fail(path, "frames are not 64x64x3");
  }
  const auto frames = get<std::uint64_t>(&h[24]);
  if (frames > (size - kDatasetHeaderBytes) / kDatasetRecordBytes ||
      size != kDatasetHeaderBytes + frames * kDatasetRecordBytes) {
    fail(path, "size " + std::to_string(size) + " bytes does not match " + std::to_string(frames) + " frames");
  }
  Dataset d;
  d.seed = get<std::uint64_t>(&h[32]);
  d.pixels.resize(static_cast<std::size_t>(frames) * hal::kImageValues);
  d.info.resize(static_cast<std::size_t>(frames));
  std::uint32_t crc = 0;
  std::array<std::uint8_t, kDatasetRecordBytes> record{};
  for (std::size_t i = 0; i < d.info.size(); ++i) {
    in.read(reinterpret_cast<char*>(record.data()), static_cast<std::streamsize>(record.size()));
    if (!in) fail(path, "read failed at frame " + std::to_string(i));
    crc = base::crc32_update(crc, record);
    std::memcpy(d.pixels.data() + i * hal::kImageValues, record.data(), hal::kImageValues);
    const std::uint8_t* meta = record.data() + hal::kImageValues;
    d.info[i] = {get_float(meta), get_float(meta + 4), get_float(meta + 8), get_float(meta + 12)};
  }
  if (crc != get<std::uint32_t>(&h[40])) fail(path, "records checksum mismatch (corrupted frames)");
  return d;
}

}  // namespace erm::sim
