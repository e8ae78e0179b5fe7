#pragma once
// Drives recorded tick by tick for the detector study (issue 28). Each drive is a closed-loop
// run with no response (responder "none", a ULe nothing reaches: the policy drives throughout),
// and every tick keeps what any detector needs: the whole frame's e_t, the corridor's, the
// vehicle's motion (arming, the corridor's curvature) and where the car is (the road's arc
// length; the gap to the obstacle's place). Replaying a detector over a drive
// (detector_replay.hpp) gives the closed loop's triggers up to its first response exactly: the
// trajectory does not depend on the detector until a response takes the wheel.
//
// Nominal drives (obstacle_seen = false) are a scenario's approach with the camera blind to the
// obstacle; they end where the unseen obstacle is. Obstacle drives show it; they end in it.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "sim/experiment/closed_loop.hpp"

namespace erm::sim {

struct SeriesTick {
  double error = 0.0;           // e_t of the whole frame
  double corridor_error = 0.0;  // e_t over the corridor ahead (the mask of the path's curvature)
  double speed_mps = 0.0;
  double yaw_rate_radps = 0.0;
  double route_s_m = 0.0;     // the car's place along the road loop (rear axle), for baselines
  double along_lane_m = 0.0;  // to the obstacle's place, centre to centre
  double bumper_gap_m = 0.0;  // to the obstacle, bumper to bumper
};

struct DriveSeries {
  int scenario_id = 0;
  char location = '?';
  std::uint64_t seed = 0;
  std::uint32_t replication = 0;
  bool obstacle_seen = true;
  std::vector<SeriesTick> ticks;
  double hours() const noexcept;  // simulated driving time
};

struct DriveSetup {
  std::vector<Scenario> scenarios;
  int drives_per_scenario = 0;
  std::uint64_t seed = 1;
  double speed_kmh = 20.0;
  bool obstacle_seen = false;
  bool poles_seen = true;  // false: the camera leaves the lamp posts out (a study of what they do)
  detection::CorridorConfig corridor{};
  std::string model_path;
  unsigned jobs = 2;
};

// One drive (the model is the caller's: one per thread).
DriveSeries record_drive(const Scenario& scenario, std::uint64_t seed, std::uint32_t replication, double speed_kmh,
                         bool obstacle_seen, const detection::CorridorConfig& corridor, ErrorModel& model, bool poles_seen = true);

// Every scenario x drive, in that order whatever the thread count.
std::vector<DriveSeries> record_drives(const DriveSetup& setup, const std::function<void(std::size_t, std::size_t)>& progress);

// A compact binary file (format "erm-series/1"): the drives above, for re-running a study
// without re-rendering. Throws cli::InputError naming the file on a damaged one.
void write_series(const std::string& path, const std::vector<DriveSeries>& drives);
std::vector<DriveSeries> read_series(const std::string& path);

}  // namespace erm::sim
