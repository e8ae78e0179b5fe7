#include "sim/experiment/drive_series.hpp"

#include <chrono>
#include <cmath>
#include <cstring>

#include "runtime/host/cli/atomic_output.hpp"
#include "runtime/host/cli/input_file.hpp"
#include "runtime/host/cli/number_file.hpp"
#include "sim/experiment/campaign.hpp"
#include "sim/world/town_map.hpp"

namespace erm::sim {

double DriveSeries::hours() const noexcept {
  return static_cast<double>(ticks.size()) * std::chrono::duration<double>(hal::kTickPeriod).count() / 3600.0;
}

DriveSeries record_drive(const Scenario& scenario, std::uint64_t seed, std::uint32_t replication, double speed_kmh,
                         bool obstacle_seen, const detection::CorridorConfig& corridor, ErrorModel& model, bool poles_seen) {
  RunSpec spec;
  spec.scenario = &scenario;
  spec.seed = seed;
  spec.replication = replication;
  spec.target_speed_kmh = speed_kmh;
  spec.trigger = TriggerMode::detector;
  spec.ule = detection::kUleNeverFires;  // the policy drives throughout
  spec.responder = "none";
  spec.camera_sees_obstacle = obstacle_seen;
  spec.camera_sees_poles = poles_seen;
  spec.detector.signal = executive::DetectorSignal::corridor;  // so the supervisor reports the corridor's e_t
  spec.detector.corridor = corridor;

  DriveSeries drive;
  drive.scenario_id = scenario.id;
  drive.location = scenario.location;
  drive.seed = seed;
  drive.replication = replication;
  drive.obstacle_seen = obstacle_seen;
  spec.on_tick = [&](const executive::TickOutput& out, const Episode& episode) {
    const ObstacleDistance d = episode.obstacle_distance();
    if (d.along_lane_m < 0.0) return;  // past the obstacle's place: not its approach any more
    const VehicleState& v = episode.vehicle();
    SeriesTick t;
    t.error = out.error;
    t.corridor_error = out.detector_input;
    t.speed_mps = v.speed_mps;
    t.yaw_rate_radps = v.yaw_rate_radps;
    t.route_s_m = episode.map().road().locate(v.pose.position()).s_m;
    t.along_lane_m = d.along_lane_m;
    t.bumper_gap_m = d.bumper_gap_m;
    drive.ticks.push_back(t);
  };
  (void)run_closed_loop(spec, model);
  return drive;
}

std::vector<DriveSeries> record_drives(const DriveSetup& setup, const std::function<void(std::size_t, std::size_t)>& progress) {
  struct Job {
    const Scenario* scenario;
    std::uint32_t replication;
  };
  std::vector<Job> jobs;
  for (const Scenario& s : setup.scenarios)
    for (int r = 0; r < setup.drives_per_scenario; ++r) jobs.push_back({&s, static_cast<std::uint32_t>(r)});
  std::vector<DriveSeries> drives(jobs.size());
  run_with_models(
      jobs.size(), setup.jobs, setup.model_path,
      [&](std::size_t k, ErrorModel& model) {
        drives[k] = record_drive(*jobs[k].scenario, setup.seed, jobs[k].replication, setup.speed_kmh, setup.obstacle_seen,
                                 setup.corridor, model, setup.poles_seen);
      },
      progress);
  return drives;
}

// ---- the file: "erm-series/1\n", the drive count, then per drive its header and ticks ----
namespace {

constexpr char kMagic[] = "erm-series/1\n";
constexpr std::size_t kMagicBytes = sizeof(kMagic) - 1;
constexpr std::uint64_t kMaxSeriesFileBytes = 4ull << 30;

struct DriveHeader {  // as stored (host byte order: a cache, not an exchange format)
  std::int32_t scenario_id;
  char location;
  std::uint8_t obstacle_seen;
  std::uint16_t reserved;
  std::uint32_t replication;
  std::uint32_t tick_count;
  std::uint64_t seed;
};
static_assert(sizeof(SeriesTick) == 7 * sizeof(double), "SeriesTick is stored as it is laid out");

}  // namespace

void write_series(const std::string& path, const std::vector<DriveSeries>& drives) {
  cli::AtomicOutput out(path, std::ios::out | std::ios::binary);
  out.write(kMagic, kMagicBytes);
  const std::uint64_t count = drives.size();
  out.write(reinterpret_cast<const char*>(&count), sizeof count);
  for (const DriveSeries& d : drives) {
    const DriveHeader h{d.scenario_id, d.location, d.obstacle_seen ? std::uint8_t{1} : std::uint8_t{0}, 0, d.replication,
                        static_cast<std::uint32_t>(d.ticks.size()), d.seed};
    out.write(reinterpret_cast<const char*>(&h), sizeof h);
    out.write(reinterpret_cast<const char*>(d.ticks.data()), static_cast<std::streamsize>(d.ticks.size() * sizeof(SeriesTick)));
  }
  out.commit();
}

std::vector<DriveSeries> read_series(const std::string& path) {
  const std::string bytes = cli::read_file_text(path, kMaxSeriesFileBytes, "a series file");
  std::size_t at = 0;
  auto take = [&](void* into, std::size_t n, const char* what) {
    if (bytes.size() - at < n) throw cli::InputError(path + ": truncated in " + what);
    std::memcpy(into, bytes.data() + at, n);
    at += n;
  };
  if (bytes.compare(0, kMagicBytes, kMagic) != 0) throw cli::InputError(path + ": not an erm-series/1 file");
  at = kMagicBytes;
  std::uint64_t count = 0;
  take(&count, sizeof count, "the drive count");
  if (count > bytes.size() / sizeof(DriveHeader)) throw cli::InputError(path + ": drive count " + std::to_string(count) + " exceeds the file");
  std::vector<DriveSeries> drives(count);
  for (DriveSeries& d : drives) {
    DriveHeader h{};
    take(&h, sizeof h, "a drive's header");
    d.scenario_id = h.scenario_id;
    d.location = h.location;
    d.obstacle_seen = h.obstacle_seen != 0;
    d.replication = h.replication;
    d.seed = h.seed;
    if (h.tick_count > (bytes.size() - at) / sizeof(SeriesTick)) throw cli::InputError(path + ": truncated in a drive's ticks");
    d.ticks.resize(h.tick_count);
    take(d.ticks.data(), h.tick_count * sizeof(SeriesTick), "a drive's ticks");
  }
  if (at != bytes.size()) throw cli::InputError(path + ": " + std::to_string(bytes.size() - at) + " bytes after the last drive");
  return drives;
}

}  // namespace erm::sim
