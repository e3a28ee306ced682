// The trace of a run: one record per automaton cycle and one per transition, ignored event and
// fault. Records are fixed-size and trivially copyable; the control thread pushes them into a
// preallocated SPSC ring (a full ring drops records and counts them) and a non-real-time
// consumer drains it (the engine's drain thread in real time, the run loop in simulated time).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace mmca::runtime {

// Values per cycle record: the interface's columns (measured channels, desired channels, probe
// columns: 48 for the door world run) followed by the automaton's model variables. Sized for the
// door world plus 48 model variables; what does not fit is cut (Engine::trace_columns).
inline constexpr int kTraceValues = 96;

enum class TraceKind : std::uint8_t {
  Cycle,       // one automaton cycle: values = measured, desired, probe (trace_columns()), then
               // the model variables (Program::variables) after the cycle, model_count of them
  Transition,  // node -> target on event
  Ignored,     // event reported with no TRANSITION in the node (logged and ignored)
  End,         // the automaton reached End
  Fault,       // a fault stopped the engine (Engine::fault() has the message)
  Swap,        // a reconfiguration was applied at this cycle boundary
};

const char* trace_kind_name(TraceKind kind);

struct TraceRecord {
  TraceKind kind = TraceKind::Cycle;
  std::uint8_t automaton = 0;
  std::int16_t node = -1;         // the node the cycle ran in (for Transition: the source)
  std::int16_t event = -1;        // event index in the node's type (Transition, Ignored)
  std::int16_t target = -1;       // target node (Transition; -1 = End)
  std::int32_t generation = 0;    // program generation of the automaton (swaps count up)
  std::int64_t t_ns = 0;          // the cycle's deadline, engine clock
  std::int32_t latency_ns = 0;    // wake-up after the deadline
  std::int32_t exec_ns = 0;       // wake-up to end of this automaton's cycle
  std::uint16_t value_count = 0;  // values in use (interface columns + model variables)
  std::uint16_t model_count = 0;  // the last model_count values are the model variables
  std::array<double, kTraceValues> values{};
};

using TraceSink = std::function<void(const TraceRecord&)>;

}  // namespace mmca::runtime
