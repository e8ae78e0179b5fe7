#pragma once
// The responders by name, for configuration files and command lines: "bo" (GP-UCB, the
// method), the paper's baselines "random" and "none", the heuristic "brake" (full brake at
// the trigger), and "hold:A1:A2", one action held through the response (A1, A2 in [0, 1],
// METHOD.md section 6; for studies of the objective). Start-up code only: it allocates the
// responder on the heap.

#include <cstdint>
#include <memory>
#include <string>

#include "algorithms/bo/gp_ucb_responder.hpp"
#include "algorithms/bo/responder.hpp"
#include "hal/types/action.hpp"

namespace erm::bo {

inline constexpr const char* kResponderNames = "bo, random, none, brake, hold:A1:A2";

// "hold:A1:A2" -> the held action (both in [0, 1]); false for any other name.
bool parse_held_action(const std::string& name, hal::Action& out);

// nullptr for an unknown name or a `bo_config` that validate() refuses. `seed` seeds the
// random responder and GP-UCB's random first action (it replaces bo_config.seed).
std::unique_ptr<Responder> make_responder(const std::string& name, std::uint64_t seed,
                                          const ResponderConfig& bo_config = {});

}  // namespace erm::bo
