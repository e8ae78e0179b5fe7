#pragma once
// The simulator's step API (issue 4): state and action in -> state, camera image, events. An
// Episode (physics, collisions, road events, time series) with the forward camera attached:
// each step advances the episode one 20 Hz tick and renders what the camera sees at the end of
// it into the caller's image.
//
// A separate module so that the episode stays free of rendering: runs that need no pictures
// (the no-action sweeps, the hour test) link erm_episode alone; this one links both
// (simulator -> episode, render -> world).
//
// Start-up (the constructor) allocates: the renderer's buffers and the obstacle's primitives.
// A step allocates nothing (tests/unit/test_episode.cpp proves it), so the same code can run
// in-process for experiments and, later, behind a CAN bridge.

#include <cstdint>
#include <vector>

#include "hal/types/action.hpp"
#include "hal/types/image.hpp"
#include "sim/episode/episode.hpp"
#include "sim/render/camera.hpp"
#include "sim/render/lighting.hpp"
#include "sim/render/primitive.hpp"
#include "sim/render/renderer.hpp"

namespace erm::sim {

class Simulator {
 public:
  // The episode's map must outlive the simulator. The camera frame of tick k carries noise
  // from the stream (noise_seed, k); precondition: validate(camera) is "".
  Simulator(Episode episode, const CameraConfig& camera, const Lighting& lighting,
            std::uint64_t noise_seed);

  // Episode::step, then the frame at the new state into `frame` (frame.sequence = the tick).
  // After the end the episode does not move and the frame shows the final state.
  StepResult step(const hal::Action& action, Driver driver, hal::Image& frame);
  // The frame at the current state (e.g. the first one, before any step), same stream.
  void render(hal::Image& frame) noexcept;
  // A study of the objective, not a scenario: from now on the camera does not see the obstacle;
  // the episode still has it (distances, the trigger, collisions).
  void hide_obstacle_from_camera() noexcept { obstacle_.clear(); }

  Episode& episode() noexcept { return episode_; }
  const Episode& episode() const noexcept { return episode_; }
  const VehicleState& vehicle() const noexcept { return episode_.vehicle(); }
  const Renderer& renderer() const noexcept { return renderer_; }
  const Lighting& lighting() const noexcept { return lighting_; }

 private:
  Episode episode_;
  Renderer renderer_;
  Lighting lighting_;
  std::uint64_t noise_seed_;
  std::vector<ObstaclePrimitive> obstacle_;  // world frame, converted once
};

// The episode's obstacle parts as the renderer's primitives (world frame, colours kept).
std::vector<ObstaclePrimitive> render_primitives(const std::vector<ObstacleBody>& parts);

}  // namespace erm::sim
