#pragma once
// The responders by name, for configuration files and command lines: "bo" (GP-UCB, the
// method), the paper's baselines "random" and "none", the heuristic "brake" (full brake at
// the trigger), and "hold:A1:A2", one action held through the response (A1, A2 in [0, 1],
// METHOD.md section 6; for studies of the objective). Start-up code only: it allocates the
// responder on the heap.
//
// Variants of bo, so that a campaign compares them with the method in the same draws:
//   bo-fixed    the kernel's hyperparameters fixed (length-scale 0.1, output scale 0.01)
//               instead of MAP-fitted at every step (D2's option, the default)
//   bo-zero     the first campaign's GP: zero prior mean, fixed hyperparameters
//   bo-centred  the first campaign's best variant: bo-zero with the penalised rates centred on
//               their mean
//   bo-mse255   the rates taken in the first campaign's unit of e_t (D1's sensitivity: how
//               much the rates weigh against the age penalty)

#include <cstdint>
#include <memory>
#include <string>

#include "algorithms/bo/gp_ucb_responder.hpp"
#include "algorithms/bo/responder.hpp"
#include "hal/types/action.hpp"

namespace erm::bo {

inline constexpr const char* kResponderNames =
    "bo, random, none, brake, hold:A1:A2, bo-fixed, bo-zero, bo-centred, bo-mse255";

// For a bo variant's name, `config` with the variant's change; false (config untouched) for
// any other name, "bo" included.
bool apply_bo_variant(const std::string& name, ResponderConfig& config);

// "hold:A1:A2" -> the held action (both in [0, 1]); false for any other name.
bool parse_held_action(const std::string& name, hal::Action& out);

// nullptr for an unknown name or a `bo_config` that validate() refuses. `seed` seeds the
// random responder and GP-UCB's random first action (it replaces bo_config.seed).
std::unique_ptr<Responder> make_responder(const std::string& name, std::uint64_t seed,
                                          const ResponderConfig& bo_config = {});

}  // namespace erm::bo
