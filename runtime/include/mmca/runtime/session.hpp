// A run of one program on one interface: the library side of `mmca run`, and what a sweep, a
// test, the Python module or a live view drives when it wants "run this spec on that backend".
//
//   runtime::SessionOptions o;                  // backend, interface/automaton options, events
//   runtime::Session session(program, o);       // creates the interface, binds the automaton
//   session.on_transition([](const TransitionRow& t) { ... });   // optional, as they happen
//   runtime::RunResult r = session.run(duration_s);
//   session.trace();                            // every cycle record, with its column names
//
// The session records the engine's trace in memory: the cycle records (TraceTable) and the
// transitions decoded to node and event names. Injected events (EVENT@S) split the run into
// chunks at their times; an event the active node does not declare is traced as ignored (with
// its name), and an injected event that has a WHEN guard is taken whatever the guard's value:
// the row says so (`forced`). Names that no node declares are refused up front.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "mmca/ir/ir.hpp"
#include "mmca/runtime/engine.hpp"
#include "mmca/runtime/interface.hpp"
#include "mmca/runtime/registry.hpp"
#include "mmca/runtime/trace_table.hpp"

namespace mmca::runtime {

/// The interface a program runs on: the one its spec names, else the default Puma560_XR4000.
inline std::string interface_name_of(const ir::Program& program) {
  return program.interface.name.empty() ? std::string("Puma560_XR4000") : program.interface.name;
}

/// A sensor-driven event reported to the automaton at an engine time.
struct EventInjection {
  double t_s = 0.0;
  std::string event;
};

struct SessionOptions {
  std::string backend = "sim";
  /// The interface to create; empty: the program's INTERFACE.
  std::string interface_name;
  InterfaceOptions interface_options;
  EngineOptions engine;
  AutomatonOptions automaton;
  std::vector<EventInjection> injections;  // any order
  /// Cycle records kept in memory (the rest are counted in TraceTable::dropped).
  std::size_t max_cycle_records = 4'000'000;
};

/// One decoded transition-like trace record (transition, ignored event, End).
struct TransitionRow {
  double t_s = 0.0;
  int automaton = 0;
  std::string from, event, to;
  std::string kind;       // trace_kind_name: "transition", "ignored", "end"
  bool injected = false;  // the event came from an injection (EVENT@S)
  bool forced = false;    // injected, and the event has a WHEN guard the injection overrode
};

/// The injections' event names that no node of `program` declares ("did you mean" is the
/// caller's): Session refuses them with std::invalid_argument.
std::vector<std::string> unknown_event_names(const ir::Program& program,
                                             const std::vector<EventInjection>& injections);

class Session {
 public:
  /// Creates the interface (registry lookup by name and backend) and binds the automaton.
  /// Throws BindError (the spec does not fit the interface or a primitive) and
  /// std::invalid_argument (a bad interface option).
  Session(std::shared_ptr<const ir::Program> program, SessionOptions options,
          const InterfaceRegistry& interfaces = global_interfaces(),
          const PrimitiveRegistry& primitives = global_primitives());
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  /// Called for every transition row as it is drained from the trace (not on the control
  /// thread in real time).
  void on_transition(std::function<void(const TransitionRow&)> callback);
  /// Called for every trace record (cycles too) before the session stores it, on the same
  /// thread as on_transition (a live view: report::Monitor::on_record).
  void on_record(std::function<void(const TraceRecord&)> callback);

  /// Runs for `duration_s` of engine time, or until End or a fault; injections apply at their
  /// times. Can be called once.
  RunResult run(double duration_s);

  const std::string& interface_name() const { return interface_name_; }
  Interface& interface() { return *iface_; }
  Engine& engine() { return *engine_; }
  const Engine& engine() const { return *engine_; }
  const TraceTable& trace() const { return trace_; }
  const std::vector<TransitionRow>& transitions() const { return transitions_; }
  /// The node a cycle record ran in ("End" after End).
  std::string node_name(const TraceRecord& r) const;

 private:
  void record(const TraceRecord& r);
  void mark_injected(const ir::Program& p, const TraceRecord& r, TransitionRow& row);

  SessionOptions options_;
  std::string interface_name_;
  std::unique_ptr<Interface> iface_;
  std::unique_ptr<Engine> engine_;
  TraceTable trace_;
  std::vector<TransitionRow> transitions_;
  std::function<void(const TransitionRow&)> on_transition_;
  std::function<void(const TraceRecord&)> on_record_;
  std::string pending_injection_;  // injected, not yet consumed by a cycle
};

}  // namespace mmca::runtime
