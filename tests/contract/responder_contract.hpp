#pragma once
// The contract every bo::Responder keeps (algorithms/bo/responder.hpp), as clauses that any
// responder can be put through: made fresh by a factory for each clause, driven through whole
// responses on a toy plant whose error follows the actions. A clause returns "" when kept, or
// one line saying how it was broken, so the same clauses serve the registry's responders and
// the deliberately broken ones that show each clause can fail.

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>

#include "algorithms/bo/responder.hpp"

namespace erm::contract {

// A fresh responder of the kind under test, seeded with `seed`.
using MakeResponder = std::function<std::unique_ptr<bo::Responder>(std::uint64_t seed)>;

struct ResponderUnderTest {
  MakeResponder make;
  bool reads_error = false;  // what the registry says: e_t steers its actions
};

struct ResponderClause {
  const char* name;
  std::string (*check)(const ResponderUnderTest& responder);
};

// Steps of one response in the clauses: the paper's N.
inline constexpr std::size_t kContractSteps = 30;

std::span<const ResponderClause> responder_clauses();

}  // namespace erm::contract
