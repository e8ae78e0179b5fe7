#include "runtime/host/telemetry_io/telemetry_writer.hpp"

#include <cmath>

#include "hal/base/message_text.hpp"

namespace erm::executive {
namespace {

// Shortest text that reads back to the same double; empty for NaN/Inf (CSV has no such value).
void write_number(std::ostream& out, double v) {
  if (std::isfinite(v)) out << base::format_number(v);
}

const char* kTelemetryHeader =
    "tick,time_ns,state,error,margin,a1,a2,response_step,compute_us,responder_status,flags\n";

void write_row(std::ostream& out, const TickOutput& r) {
  out << r.tick << ',' << r.now.time_since_epoch().count() << ',' << to_string(r.state) << ',';
  write_number(out, r.error);
  out << ',';
  write_number(out, r.margin);
  out << ',';
  write_number(out, r.action.a1);
  out << ',';
  write_number(out, r.action.a2);
  out << ',' << r.response_step << ',' << r.compute_us << ',' << base::to_string(r.responder_status) << ','
      << flag_names(r.flags) << '\n';
}

void write_object(cli::JsonWriter& json, const TickOutput& r) {
  json.begin_object();
  json.field("tick", static_cast<std::uint64_t>(r.tick));
  json.field("time_ns", static_cast<std::int64_t>(r.now.time_since_epoch().count()));
  json.field("state", to_string(r.state));
  json.field("error", r.error);  // NaN prints as null
  json.field("margin", r.margin);
  json.field("a1", r.action.a1);
  json.field("a2", r.action.a2);
  json.field("response_step", static_cast<std::uint64_t>(r.response_step));
  json.field("compute_us", static_cast<std::uint64_t>(r.compute_us));
  json.field("responder_status", base::to_string(r.responder_status));
  json.key("flags").begin_array();
  for (std::size_t k = 0; k < kTickFlagCount; ++k)
    if (has(r.flags, tick_flag(k))) json.value(to_string(tick_flag(k)));
  json.end_array();
  json.end_object();
}

}  // namespace

std::string flag_names(std::uint16_t flags) {
  std::string names;
  for (std::size_t k = 0; k < kTickFlagCount; ++k) {
    if (!has(flags, tick_flag(k))) continue;
    if (!names.empty()) names += '|';
    names += to_string(tick_flag(k));
  }
  return names;
}

void write_telemetry_csv(std::ostream& out, std::span<const TickOutput> records) {
  out << kTelemetryHeader;
  for (const auto& r : records) write_row(out, r);
}

void write_telemetry_csv(std::ostream& out, const base::IRingBuffer<TickOutput>& records) {
  out << kTelemetryHeader;
  for (std::size_t k = 0; k < records.size(); ++k) write_row(out, records[k]);
}

void write_telemetry_json(cli::JsonWriter& json, std::span<const TickOutput> records) {
  json.begin_array();
  for (const auto& r : records) write_object(json, r);
  json.end_array();
}

void write_telemetry_json(cli::JsonWriter& json, const base::IRingBuffer<TickOutput>& records) {
  json.begin_array();
  for (std::size_t k = 0; k < records.size(); ++k) write_object(json, records[k]);
  json.end_array();
}

void write_transitions_csv(std::ostream& out, const base::IRingBuffer<Transition>& transitions) {
  out << "tick,from,to,reason\n";
  for (std::size_t k = 0; k < transitions.size(); ++k) {
    const Transition& t = transitions[k];
    out << t.tick << ',' << to_string(t.from) << ',' << to_string(t.to) << ',' << to_string(t.reason) << '\n';
  }
}

void write_transitions_json(cli::JsonWriter& json, const base::IRingBuffer<Transition>& transitions) {
  json.begin_array();
  for (std::size_t k = 0; k < transitions.size(); ++k) {
    const Transition& t = transitions[k];
    json.begin_object();
    json.field("tick", static_cast<std::uint64_t>(t.tick));
    json.field("from", to_string(t.from));
    json.field("to", to_string(t.to));
    json.field("reason", to_string(t.reason));
    json.end_object();
  }
  json.end_array();
}

TelemetryStream::TelemetryStream(const std::string& path)
    : out_(path, std::ios::out, cli::AtomicOutput::Temporary::partial) {
  const bool json = path.size() >= 5 && path.compare(path.size() - 5, 5, ".json") == 0;
  if (json) {
    json_ = std::make_unique<cli::JsonWriter>(out_);
    json_->begin_array();
  } else {
    out_ << kTelemetryHeader;
  }
  out_.flush();
}

TelemetryStream::~TelemetryStream() = default;

void TelemetryStream::append(const TickOutput& record) {
  if (json_) write_object(*json_, record);
  else write_row(out_, record);
  if (++records_ % kChunkRecords == 0) out_.flush();
}

void TelemetryStream::finish() {
  if (json_) {
    json_->end_array();
    json_.reset();  // its destructor ends the text with a newline
  }
  out_.commit();
}

}  // namespace erm::executive
