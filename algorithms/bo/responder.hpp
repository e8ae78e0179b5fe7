#pragma once
// What owns the actuators during an emergency response (METHOD.md section 5): N ticks, one
// step each. The GP-UCB responder and the paper's baselines (random, no action) share this
// interface, so the supervisor and the experiments treat them alike.
//
// The contract every responder keeps (tests/contract/responder_contract.hpp checks it on each
// one of the registry):
// - step()'s action is in [0, 1]^2 whatever the inputs (a policy action outside it included).
// - A non-finite `error` is bad input, the same for every responder whether or not e_t steers
//   it: status not_finite and hal::kSafeAction (full brake, wheels straight). A responder that
//   ignored it would hide a broken observation from a caller that reads only the status.
// - begin() starts afresh: a response depends only on the responder's configuration (its seed
//   included) and on its own inputs, never on an earlier response.
// - After construction, begin() and step() allocate nothing (the tick path).

#include <cstddef>
#include <span>

#include "hal/base/status.hpp"
#include "hal/types/action.hpp"

namespace erm::bo {

struct ResponseStep {
  hal::Action action;                      // always in [0, 1]^2: apply it
  base::Status status = base::Status::ok;  // not ok: `action` is the documented fallback
};

// Every responder's answer to a non-finite error (see above).
inline constexpr ResponseStep kNotFiniteStep{hal::kSafeAction, base::Status::not_finite};

class Responder {
 public:
  virtual ~Responder() = default;

  virtual const char* name() const noexcept = 0;

  // Starts a response. `errors_before` are the errors of the ticks before the trigger tick,
  // oldest first (the detector's window without its newest value): the smoothing filter's history.
  virtual void begin(std::span<const double> errors_before) noexcept = 0;

  // Response step i = 1, 2, ... at one tick: `error` is this tick's e_t (the outcome of the
  // previous step's action), `policy_action` what the policy would do now.
  virtual ResponseStep step(double error, hal::Action policy_action) noexcept = 0;
};

}  // namespace erm::bo
