#include "mmca/runtime/engine.hpp"

#include <algorithm>
#include <mutex>
#include <stdexcept>
#include <string>

#include "mmca/runtime/monitor.hpp"

#include "engine_slot.hpp"

namespace mmca::runtime {

const char* stop_reason_name(StopReason reason) {
  switch (reason) {
    case StopReason::AllEnded:
      return "all_ended";
    case StopReason::Duration:
      return "duration";
    case StopReason::Requested:
      return "requested";
    case StopReason::Fault:
      return "fault";
  }
  return "?";
}

const char* trace_kind_name(TraceKind kind) {
  switch (kind) {
    case TraceKind::Cycle:
      return "cycle";
    case TraceKind::Transition:
      return "transition";
    case TraceKind::Ignored:
      return "ignored";
    case TraceKind::End:
      return "end";
    case TraceKind::Fault:
      return "fault";
    case TraceKind::Swap:
      return "swap";
  }
  return "?";
}

const char* fault_kind_name(FaultKind kind) {
  switch (kind) {
    case FaultKind::None:
      return "none";
    case FaultKind::PrimitiveThrew:
      return "primitive_threw";
    case FaultKind::NonFiniteDesired:
      return "non_finite_desired";
    case FaultKind::InterfaceTimeout:
      return "interface_timeout";
    case FaultKind::OverrunStreak:
      return "overrun_streak";
    case FaultKind::InterfaceThrew:
      return "interface_threw";
    case FaultKind::MonitorViolation:
      return "monitor_violation";
    case FaultKind::FaultEvent:
      return "fault_event";
    case FaultKind::EntryRange:
      return "entry_range";
  }
  return "?";
}

Engine::Engine(Interface& iface, EngineOptions options)
    : iface_(iface), options_(options), fault_(std::make_unique<FaultCell>()) {
  const InterfaceInfo& info = iface_.info();
  measured_ = State(info.sensors);
  write_ = State(info.command);
  trace_ =
      std::make_unique<SpscQueue<TraceRecord>>(std::max<std::size_t>(options_.trace_capacity, 16));
  for (const auto& ch : info.sensors) {
    for (int i = 0; i < ch.size; ++i) columns_.push_back(ch.name + "[" + std::to_string(i) + "]");
  }
  for (const auto& ch : info.command) {
    for (int i = 0; i < ch.size; ++i) {
      columns_.push_back("desired." + ch.name + "[" + std::to_string(i) + "]");
    }
  }
  for (const auto& p : info.probe_columns) columns_.push_back(p);
  if (columns_.size() > static_cast<std::size_t>(kTraceValues)) columns_.resize(kTraceValues);
}

Engine::~Engine() {
  request_stop();
  if (control_.joinable()) control_.join();
  if (drainer_.joinable()) drainer_.join();
}

void Engine::check_running_for_add() const {
  if (begun_ || running()) throw std::logic_error("Engine::add: the engine has already run");
}

int Engine::add(std::shared_ptr<const ir::Program> program, AutomatonOptions options,
                const PrimitiveRegistry& registry) {
  check_running_for_add();
  auto automaton =
      std::make_unique<Automaton>(program, std::move(options), registry, iface_.info());
  attach_monitor(*automaton);
  if (slots_.size() >= 255) throw BindError("Engine::add: at most 255 automata");
  for (const auto& other : slots_) {
    for (int c = 0; c < write_.channel_count(); ++c) {
      if (automaton->owns(c) && other->current->owns(c)) {
        throw BindError("automaton '" + automaton->options().name + "' and automaton '" +
                        other->current->options().name + "' both drive channel '" +
                        iface_.info().command[static_cast<std::size_t>(c)].name +
                        "'; give each its own channels (AutomatonOptions::channels)");
      }
    }
  }
  auto slot = std::make_unique<Slot>();
  slot->registry = &registry;
  slot->options = automaton->options();
  slot->options.verified_bounds = nullptr;  // the bounds belong to this program only
  slot->period_ns = automaton->period_ns();
  slot->programs.push_back(std::move(program));
  slot->current = std::move(automaton);
  slot->latest = slot->current.get();
  std::lock_guard<std::mutex> lock(mutex_);
  slots_.push_back(std::move(slot));
  due_.assign(slots_.size(), 0);
  return static_cast<int>(slots_.size()) - 1;
}

// EngineOptions::monitors: the program's invariants and verified bounds, compiled here (off the
// control thread). A Monitor that does not fit the program is a BindError.
void Engine::attach_monitor(Automaton& automaton) const {
  if (!options_.monitors) return;
  try {
    automaton.attach_monitor(std::make_unique<Monitor>(automaton.program(), iface_.info().sensors,
                                                       automaton.options().verified_bounds.get()));
  } catch (const std::invalid_argument& e) {
    throw BindError("automaton '" + automaton.options().name + "': " + e.what());
  }
}

void Engine::set_trace_sink(TraceSink sink) {
  if (running()) throw std::logic_error("Engine::set_trace_sink while running");
  sink_ = std::move(sink);
}

std::vector<std::string> Engine::trace_columns() const {
  return columns_;
}

std::vector<std::string> Engine::model_columns(int a, int generation) const {
  std::vector<std::string> out;
  const auto p = program(a, generation);
  const std::size_t room = static_cast<std::size_t>(kTraceValues) - columns_.size();
  for (std::size_t v = 0; p && v < p->variables.size() && v < room; ++v)
    out.push_back("model." + p->variables[v].name);
  return out;
}

// ---- access ------------------------------------------------------------------------------

AutomatonStatus Engine::status(int a) const {
  const Slot& s = *slots_.at(static_cast<std::size_t>(a));
  AutomatonStatus st;
  std::int64_t t = 0;
  std::int64_t entry = 0;
  std::int64_t event_t = 0;
  for (;;) {
    const std::uint32_t q1 = s.seq.load(std::memory_order_acquire);
    if (q1 & 1u) continue;
    st.node = s.st_node.load(std::memory_order_relaxed);
    st.generation = s.st_generation.load(std::memory_order_relaxed);
    st.last_event = s.st_event.load(std::memory_order_relaxed);
    st.last_event_node = s.st_event_node.load(std::memory_order_relaxed);
    event_t = s.st_event_t.load(std::memory_order_relaxed);
    t = s.st_t.load(std::memory_order_relaxed);
    entry = s.st_entry.load(std::memory_order_relaxed);
    st.ended = s.st_ended.load(std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_acquire);
    if (s.seq.load(std::memory_order_relaxed) == q1) break;
  }
  st.cycles = s.cycles.load(std::memory_order_relaxed);
  st.t_s = static_cast<double>(t) * 1e-9;
  st.time_in_node_s = st.node >= 0 ? static_cast<double>(t - entry) * 1e-9 : 0.0;
  st.last_event_t_s = static_cast<double>(event_t) * 1e-9;
  std::lock_guard<std::mutex> lock(mutex_);
  const auto& programs = s.programs;
  if (st.generation >= 0 && st.generation < static_cast<int>(programs.size())) {
    const ir::Program& p = *programs[static_cast<std::size_t>(st.generation)];
    // -1 is End only once ended; before the first cycle there is no node to name.
    if ((st.node == ir::kEndNode && st.ended) ||
        (st.node >= 0 && st.node < static_cast<int>(p.nodes.size()))) {
      st.node_name = p.node_name(st.node);
    }
    if (st.last_event_node >= 0 && st.last_event_node < static_cast<int>(p.nodes.size())) {
      const auto& events = p.nodes[static_cast<std::size_t>(st.last_event_node)].events;
      if (st.last_event >= 0 && st.last_event < static_cast<int>(events.size())) {
        st.last_event_name = events[static_cast<std::size_t>(st.last_event)].name;
      }
    }
  }
  return st;
}

CycleStats Engine::stats(int a) const {
  const Slot& s = *slots_.at(static_cast<std::size_t>(a));
  CycleStats c;
  c.cycles = s.cycles.load(std::memory_order_relaxed);
  c.overruns = s.overruns.load(std::memory_order_relaxed);
  c.missed_deadlines = s.missed.load(std::memory_order_relaxed);
  c.max_overrun_streak = s.max_streak.load(std::memory_order_relaxed);
  c.period_us = static_cast<double>(s.period_ns) * 1e-3;
  const auto n = s.period_count.load(std::memory_order_relaxed);
  if (n > 0) {
    c.period_mean_us = static_cast<double>(s.period_sum.load(std::memory_order_relaxed)) /
                       static_cast<double>(n) * 1e-3;
    c.period_min_us = static_cast<double>(s.period_min.load(std::memory_order_relaxed)) * 1e-3;
    c.period_max_us = static_cast<double>(s.period_max.load(std::memory_order_relaxed)) * 1e-3;
  }
  c.jitter_us = {s.latency.quantile_ns(0.5) * 1e-3, s.latency.quantile_ns(0.99) * 1e-3,
                 static_cast<double>(s.latency.max_ns()) * 1e-3};
  c.exec_us = {s.exec.quantile_ns(0.5) * 1e-3, s.exec.quantile_ns(0.99) * 1e-3,
               static_cast<double>(s.exec.max_ns()) * 1e-3};
  return c;
}

RealtimeReport Engine::realtime_report() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return rt_report_;
}

std::optional<Fault> Engine::fault() const {
  const FaultCell& f = *fault_;
  if (!f.set.load(std::memory_order_acquire)) return std::nullopt;
  Fault out;
  out.kind = f.kind;
  out.automaton = f.automaton;
  out.node = f.node;
  out.t_s = static_cast<double>(f.t_ns) * 1e-9;
  out.message = f.message.data();
  return out;
}

std::shared_ptr<const ir::Program> Engine::program(int a, int generation) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const Slot& s = *slots_.at(static_cast<std::size_t>(a));
  if (generation < 0) return s.programs.back();
  return s.programs.at(static_cast<std::size_t>(generation));
}

}  // namespace mmca::runtime
