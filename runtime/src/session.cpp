#include "mmca/runtime/session.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace mmca::runtime {

Session::Session(std::shared_ptr<const ir::Program> program, SessionOptions options,
                 const InterfaceRegistry& interfaces, const PrimitiveRegistry& primitives)
    : options_(std::move(options)) {
  interface_name_ =
      options_.interface_name.empty() ? interface_name_of(*program) : options_.interface_name;
  iface_ = interfaces.create(interface_name_, options_.backend, options_.interface_options);
  engine_ = std::make_unique<Engine>(*iface_, options_.engine);
  engine_->add(std::move(program), options_.automaton, primitives);
  if (const auto unknown = unknown_event_names(*engine_->program(0), options_.injections);
      !unknown.empty())
    throw std::invalid_argument("no node declares the injected event '" + unknown.front() + "'");
  std::vector<std::string> columns = engine_->trace_columns();
  for (auto& c : engine_->model_columns(0)) columns.push_back(std::move(c));
  trace_ = TraceTable(std::move(columns));
  engine_->set_trace_sink([this](const TraceRecord& r) { record(r); });
  std::stable_sort(options_.injections.begin(), options_.injections.end(),
                   [](const EventInjection& a, const EventInjection& b) { return a.t_s < b.t_s; });
}

Session::~Session() = default;

void Session::on_transition(std::function<void(const TransitionRow&)> callback) {
  on_transition_ = std::move(callback);
}

void Session::on_record(std::function<void(const TraceRecord&)> callback) {
  on_record_ = std::move(callback);
}

void Session::record(const TraceRecord& r) {
  if (on_record_) on_record_(r);
  if (r.kind == TraceKind::Cycle) {
    trace_.push(r, options_.max_cycle_records);
    pending_injection_.clear();  // the cycle that popped it is over
    return;
  }
  if (r.kind != TraceKind::Transition && r.kind != TraceKind::End && r.kind != TraceKind::Ignored)
    return;
  const ir::Program& p = *engine_->program(r.automaton, r.generation);
  TransitionRow row;
  row.t_s = static_cast<double>(r.t_ns) * 1e-9;
  row.automaton = r.automaton;
  row.from = r.node >= 0 ? p.node_name(r.node) : "";
  if (r.node >= 0 && r.event >= 0) {
    row.event =
        p.nodes[static_cast<std::size_t>(r.node)].events[static_cast<std::size_t>(r.event)].name;
  }
  row.to = r.kind == TraceKind::Ignored ? "" : p.node_name(r.target);
  row.kind = trace_kind_name(r.kind);
  mark_injected(p, r, row);
  if (on_transition_) on_transition_(row);
  transitions_.push_back(std::move(row));
}

// An event record of the cycle that consumed an injection: an unknown-to-this-node injection
// is traced with event -1 (its name is the injection's); a guarded event taken by injection
// is marked forced.
void Session::mark_injected(const ir::Program& p, const TraceRecord& r, TransitionRow& row) {
  if (pending_injection_.empty()) return;
  if (r.event < 0 && r.kind == TraceKind::Ignored) row.event = pending_injection_;
  if (row.event != pending_injection_) return;
  row.injected = true;
  if (r.node >= 0 && r.event >= 0)
    row.forced = p.nodes[static_cast<std::size_t>(r.node)]
                     .events[static_cast<std::size_t>(r.event)]
                     .guard.has_value();
  pending_injection_.clear();
}

std::vector<std::string> unknown_event_names(const ir::Program& program,
                                             const std::vector<EventInjection>& injections) {
  std::vector<std::string> unknown;
  for (const auto& inj : injections) {
    const bool declared =
        std::any_of(program.nodes.begin(), program.nodes.end(), [&](const auto& n) {
          return std::any_of(n.events.begin(), n.events.end(),
                             [&](const ir::Event& e) { return e.name == inj.event; });
        });
    if (!declared && std::find(unknown.begin(), unknown.end(), inj.event) == unknown.end())
      unknown.push_back(inj.event);
  }
  return unknown;
}

std::string Session::node_name(const TraceRecord& r) const {
  if (r.node < 0) return "End";
  return engine_->program(r.automaton, r.generation)->node_name(r.node);
}

RunResult Session::run(double duration_s) {
  // Reserve for the expected cycles (bounded: a long run grows the table as it goes).
  const double cycles = duration_s * 1100.0;
  trace_.reserve(
      static_cast<std::size_t>(std::isfinite(cycles) ? std::clamp(cycles, 0.0, 4e6) : 4e6));
  RunResult result;
  double elapsed = 0.0;
  for (const auto& inj : options_.injections) {
    if (inj.t_s >= duration_s) break;
    result = engine_->run_for(inj.t_s - elapsed);
    elapsed = inj.t_s;
    if (result.reason != StopReason::Duration) return result;
    engine_->inject_event(0, inj.event);
    pending_injection_ = inj.event;
  }
  return engine_->run_for(duration_s - elapsed);
}

}  // namespace mmca::runtime
