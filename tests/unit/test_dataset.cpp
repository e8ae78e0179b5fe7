#include <catch2/catch.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "runtime/host/cli/number_file.hpp"
#include "sim/dataset/dataset_file.hpp"

using erm::sim::DatasetWriter;
using erm::sim::read_dataset;

namespace {

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("erm_test_dataset_" + name)).string();
}

// Five frames whose pixels and poses are functions of their index.
void write_sample(const std::string& path) {
  DatasetWriter w(path, 42);
  for (int i = 0; i < 5; ++i) {
    erm::hal::Image img;
    for (std::size_t k = 0; k < img.pixels.size(); ++k) img.pixels[k] = static_cast<std::uint8_t>((k * 7 + static_cast<std::size_t>(i)) % 251);
    w.add(img, {1.5f * static_cast<float>(i), -2.0f, 0.25f, 5.5f});
  }
  w.close();
}

void flip_byte(const std::string& path, std::size_t offset) {
  std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
  f.seekg(static_cast<std::streamoff>(offset));
  char c = 0;
  f.read(&c, 1);
  c = static_cast<char>(c ^ 0x10);
  f.seekp(static_cast<std::streamoff>(offset));
  f.write(&c, 1);
}

}  // namespace

TEST_CASE("dataset: frames and poses read back exactly") {
  const auto path = temp_path("roundtrip.bin");
  write_sample(path);
  REQUIRE(std::filesystem::file_size(path) == erm::sim::kDatasetHeaderBytes + 5 * erm::sim::kDatasetRecordBytes);
  const auto d = read_dataset(path);
  REQUIRE(d.frames() == 5);
  REQUIRE(d.seed == 42);
  for (std::size_t i = 0; i < 5; ++i) {
    for (std::size_t k = 0; k < erm::hal::kImageValues; k += 997) REQUIRE(d.frame(i)[k] == (k * 7 + i) % 251);
    REQUIRE(d.info[i].x_m == 1.5f * static_cast<float>(i));
    REQUIRE(d.info[i].speed_mps == 5.5f);
  }
  std::remove(path.c_str());
}

TEST_CASE("dataset: damaged files are refused with the reason") {
  const auto path = temp_path("damaged.bin");
  write_sample(path);
  flip_byte(path, erm::sim::kDatasetHeaderBytes + 3 * erm::sim::kDatasetRecordBytes + 100);
  REQUIRE_THROWS_WITH(read_dataset(path), path + ": records checksum mismatch (corrupted frames)");

  write_sample(path);
  flip_byte(path, 24);  // frame_count
  REQUIRE_THROWS_WITH(read_dataset(path), path + ": header checksum mismatch");

  write_sample(path);
  flip_byte(path, 0);
  REQUIRE_THROWS_WITH(read_dataset(path), path + ": not an erm dataset (bad magic)");

  write_sample(path);
  std::filesystem::resize_file(path, erm::sim::kDatasetHeaderBytes + 4 * erm::sim::kDatasetRecordBytes + 7);
  REQUIRE_THROWS_WITH(read_dataset(path), Catch::Contains("does not match 5 frames"));

  std::filesystem::resize_file(path, 20);
  REQUIRE_THROWS_WITH(read_dataset(path), path + ": truncated: shorter than the 48-byte header");
  std::remove(path.c_str());
  REQUIRE_THROWS_WITH(read_dataset(path), path + ": cannot open file: No such file or directory");
}

TEST_CASE("dataset: a directory or a device is refused by name, not as a short file") {
  const auto dir = std::filesystem::temp_directory_path().string();
  REQUIRE_THROWS_WITH(read_dataset(dir), dir + ": is a directory, not a file");
  REQUIRE_THROWS_WITH(read_dataset("/dev/zero"), "/dev/zero: not a regular file");
}

TEST_CASE("dataset: a writer that does not get to close() leaves the old file as it was") {
  // An interrupted erm-sim dataset (an exception, a write error) must not leave half a file in
  // place of a good one.
  const auto path = temp_path("kept.bin");
  write_sample(path);
  const auto before = std::filesystem::file_size(path);
  {
    DatasetWriter w(path, 7);
    w.add(erm::hal::Image{}, {});
  }  // destroyed without close()
  REQUIRE(std::filesystem::file_size(path) == before);
  REQUIRE(read_dataset(path).seed == 42);
  std::remove(path.c_str());
}
