#pragma once
// Host side: the supervisor's per-tick records and transitions written out for people and
// scripts -- CSV (one row per tick) and JSON (an array of objects, through cli::JsonWriter).
// Never linked into the firmware's tick path: it allocates and does I/O.
//
// Columns / keys: tick, time_ns, state, error, margin, a1, a2, response_step, compute_us,
// responder_status, flags. `error` is empty (CSV) or null (JSON) on ticks without an e_t;
// flags are TickFlag names joined by '|' (CSV) or an array of names (JSON).

#include <cstdint>
#include <ostream>
#include <span>
#include <string>

#include <memory>
#include "hal/base/ring_buffer.hpp"

#include "runtime/executive/supervisor_state.hpp"
#include "runtime/executive/tick_io.hpp"
#include "runtime/host/cli/atomic_output.hpp"
#include "runtime/host/cli/json_writer.hpp"

namespace erm::executive {

// Records as drained from the ring (oldest first) or held in the ring itself.
void write_telemetry_csv(std::ostream& out, std::span<const TickOutput> records);
void write_telemetry_csv(std::ostream& out, const base::IRingBuffer<TickOutput>& records);
void write_telemetry_json(cli::JsonWriter& json, std::span<const TickOutput> records);
void write_telemetry_json(cli::JsonWriter& json, const base::IRingBuffer<TickOutput>& records);

// Columns / keys: tick, from, to, reason.
void write_transitions_csv(std::ostream& out, const base::IRingBuffer<Transition>& transitions);
void write_transitions_json(cli::JsonWriter& json, const base::IRingBuffer<Transition>& transitions);

std::string flag_names(std::uint16_t flags);  // "frame_stale|policy_stale"; "" for none

// Telemetry written while the run goes, so that a run killed half-way keeps what it recorded:
// records go to PATH.partial (cli::AtomicOutput's partial temporary) and are flushed every
// kChunkRecords; finish() completes the file (the JSON array's end) and renames it to PATH.
// CSV, or JSON when PATH ends in .json. Host side: the harness drains the ring each tick.
class TelemetryStream {
 public:
  static constexpr std::size_t kChunkRecords = 100;  // 5 s at 20 Hz

  explicit TelemetryStream(const std::string& path);  // throws cli::InputError
  ~TelemetryStream();
  TelemetryStream(const TelemetryStream&) = delete;
  TelemetryStream& operator=(const TelemetryStream&) = delete;

  void append(const TickOutput& record);
  void finish();  // throws cli::InputError on a write error
  std::uint64_t records() const noexcept { return records_; }
  const std::string& partial_path() const { return out_.temp_path(); }

 private:
  cli::AtomicOutput out_;
  std::unique_ptr<cli::JsonWriter> json_;  // null for CSV
  std::uint64_t records_ = 0;
};

}  // namespace erm::executive
