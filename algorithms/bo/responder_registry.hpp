#pragma once
// The responders by name: the one list that configuration files, command lines, help texts
// and the campaign read. Each entry is a name (or a pattern with parameters, "hold:A1:A2"),
// one line of help, whether e_t steers it, and how to make it. Start-up code only: making a
// responder allocates it on the heap (finding a name allocates nothing).
//
// The firmware's registry, responder_registry(), holds bo (GP-UCB, the method), its variants
// (bo-fixed, bo-zero, bo-centred, bo-mse255: the earlier choices of METHOD.md section 8, so
// that a campaign compares them with the method in the same draws), the paper's baselines
// random and none, the heuristic brake, and hold:A1:A2 (one action held through the response);
// the table in responder_registry.cpp says what each is. The simulator's registry
// (sim/experiment/responder_registry.hpp) adds responders that need the simulated world; the
// firmware never links it.

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include "algorithms/bo/gp_ucb_responder.hpp"
#include "algorithms/bo/responder.hpp"
#include "hal/types/action.hpp"

namespace erm::bo {

// What a host offers responders beyond e_t and the policy's action. The firmware's responders
// need nothing (pass nullptr); a simulator-only responder reads the simulated world through a
// subclass defined on the simulator's side, so algorithms/ never sees what it holds.
class ResponderContext {
 public:
  virtual ~ResponderContext() = default;
};

// The responder `name` stands for (`name` is an instance of the entry), seeded with `seed`
// (it replaces config.seed), or nullptr: a configuration that validate() refuses, or a
// context the responder needs but did not get.
using ResponderFactory = std::unique_ptr<Responder> (*)(std::uint64_t seed, const ResponderConfig& config,
                                                        std::string_view name, const ResponderContext* context);

struct ResponderEntry {
  std::string_view name;  // "bo", or a pattern with parameters: "hold:A1:A2"
  std::string_view help;  // one line, for --help
  bool reads_error;       // e_t steers its actions (the GP-UCB family); the others ignore it
  // For a pattern: whether `full_name` is one of its instances ("hold:0:1" of "hold:A1:A2").
  // nullptr: the entry's name alone.
  bool (*matches)(std::string_view full_name) noexcept;
  ResponderFactory make;
  // A variant of bo: its change to the GP-UCB configuration; nullptr for every other entry.
  void (*bo_variant)(ResponderConfig& config) noexcept;
};

// A view of entries, each name belonging to at most one of them (the first that matches).
class ResponderRegistry {
 public:
  constexpr explicit ResponderRegistry(std::span<const ResponderEntry> entries) noexcept : entries_(entries) {}

  std::span<const ResponderEntry> entries() const noexcept { return entries_; }

  // The entry `name` belongs to, or nullptr for an unknown name (a malformed "hold:2:0" too).
  const ResponderEntry* find(std::string_view name) const noexcept;

  // nullptr for an unknown name, or as the entry's factory says.
  std::unique_ptr<Responder> make(std::string_view name, std::uint64_t seed, const ResponderConfig& config = {},
                                  const ResponderContext* context = nullptr) const;

  // Every entry's name, in order: "bo, bo-fixed, ..., hold:A1:A2" with separator ", ".
  std::string names(std::string_view separator = ", ") const;

 private:
  std::span<const ResponderEntry> entries_;
};

// The firmware's responders, named above.
const ResponderRegistry& responder_registry() noexcept;

// responder_registry().make(name, seed, bo_config): nullptr for an unknown name or a
// `bo_config` that validate() refuses.
std::unique_ptr<Responder> make_responder(std::string_view name, std::uint64_t seed,
                                          const ResponderConfig& bo_config = {});

// For a bo variant's name, `config` with the variant's change; false (config untouched) for
// any other name, "bo" included.
bool apply_bo_variant(std::string_view name, ResponderConfig& config);

// "hold:A1:A2" -> the held action (both in [0, 1]); false for any other name.
bool parse_held_action(std::string_view name, hal::Action& out) noexcept;

}  // namespace erm::bo
