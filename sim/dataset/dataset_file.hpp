#pragma once
// The nominal-driving dataset file: camera frames for VAE training, with where they were taken.
//
// Layout, little-endian, no padding between fields:
//   header, 48 bytes
//     magic        8 bytes  "ERMDSET1"
//     version      u32      1
//     width        u32      64
//     height       u32      64
//     channels     u32      3
//     frame_count  u64
//     seed         u64      what erm-sim dataset was given
//     records_crc  u32      CRC-32 (IEEE) of every record byte after the header
//     header_crc   u32      CRC-32 of the 44 header bytes before this field
//   frame_count records, 12,304 bytes each
//     pixels       12,288 bytes, HWC uint8 (hal::Image's layout)
//     x_m, y_m, yaw_rad, speed_mps   f32 each: the rear-axle pose and speed at the frame
// A reader refuses anything else: wrong magic, version or geometry, a size that is not the
// header plus frame_count records, or a checksum mismatch; and, before reading, anything but a
// regular file of at most cli::kMaxDatasetFileBytes (the whole file is held in memory).

#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "hal/types/image.hpp"
#include "runtime/host/cli/atomic_output.hpp"

namespace erm::sim {

inline constexpr char kDatasetMagic[8] = {'E', 'R', 'M', 'D', 'S', 'E', 'T', '1'};
inline constexpr std::uint32_t kDatasetVersion = 1;
inline constexpr std::size_t kDatasetHeaderBytes = 48;
inline constexpr std::size_t kDatasetRecordBytes = hal::kImageValues + 4 * sizeof(float);

struct FrameInfo {
  float x_m = 0.0f, y_m = 0.0f, yaw_rad = 0.0f, speed_mps = 0.0f;
};

// Streams records to a temporary file beside `path`; close() writes the final header (count and
// checksums) and renames it into place (cli::AtomicOutput), so a failed or interrupted run
// leaves the old file, if any, as it was. Throws cli::InputError naming the path on any I/O
// failure.
class DatasetWriter {
 public:
  DatasetWriter(const std::string& path, std::uint64_t seed);
  void add(const hal::Image& frame, const FrameInfo& info);
  void close();
  std::uint64_t frames() const noexcept { return frames_; }

 private:
  std::string path_;
  cli::AtomicOutput out_;
  std::uint64_t seed_;
  std::uint64_t frames_ = 0;
  std::uint32_t crc_ = 0;
};

struct Dataset {
  std::uint64_t seed = 0;
  std::vector<std::uint8_t> pixels;  // frame_count x 12,288, frame after frame
  std::vector<FrameInfo> info;
  std::size_t frames() const noexcept { return info.size(); }
  const std::uint8_t* frame(std::size_t i) const noexcept { return pixels.data() + i * hal::kImageValues; }
};

// Reads and checks a whole file; throws cli::InputError "path: problem".
Dataset read_dataset(const std::string& path);

}  // namespace erm::sim
