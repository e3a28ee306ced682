#include "mmca/runtime/engine.hpp"

#include "mmca/runtime/monitor.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <utility>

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

struct Engine::FaultCell {
  std::atomic<bool> set{false};
  FaultKind kind = FaultKind::None;
  int automaton = -1;
  int node = -1;
  std::int64_t t_ns = 0;
  std::array<char, 384> message{};
};

struct Engine::Slot {
  struct ProgramSwap {
    std::unique_ptr<Automaton> automaton;
    int generation = 0;
  };
  struct NodeSwap {
    std::unique_ptr<Primitive> primitive;
    Automaton::EntryChecks checks;  // the replacement node's ENTRY ranges, its own bounds
    int node = -1;
    int generation = 0;
  };
  struct Injection {
    std::array<char, 64> name{};
  };

  // control thread
  std::unique_ptr<Automaton> current;
  int generation = 0;
  std::int64_t period_ns = 0;
  std::int64_t next_ns = 0;
  std::int64_t prev_wake_ns = -1;
  std::uint64_t streak = 0;
  bool ended = false;
  int last_event = -1;
  int last_event_node = -1;
  std::int64_t last_event_ns = 0;
  ProgramSwap deferred;

  // statistics (written by the control thread, read anywhere)
  LatencyHistogram latency;
  LatencyHistogram exec;
  std::atomic<std::uint64_t> cycles{0};
  std::atomic<std::uint64_t> overruns{0};
  std::atomic<std::uint64_t> missed{0};
  std::atomic<std::uint64_t> max_streak{0};
  std::atomic<std::int64_t> period_min{std::numeric_limits<std::int64_t>::max()};
  std::atomic<std::int64_t> period_max{0};
  std::atomic<std::int64_t> period_sum{0};
  std::atomic<std::uint64_t> period_count{0};

  // status, published under a sequence lock
  std::atomic<std::uint32_t> seq{0};
  std::atomic<int> st_node{-1};
  std::atomic<int> st_generation{0};
  std::atomic<int> st_event{-1};
  std::atomic<int> st_event_node{-1};
  std::atomic<std::int64_t> st_t{0};
  std::atomic<std::int64_t> st_entry{0};
  std::atomic<std::int64_t> st_event_t{0};
  std::atomic<bool> st_ended{false};

  // mailboxes
  // Objects travel through them as std::unique_ptr: whatever is still queued when the slot goes
  // is freed by the queue's storage.
  SpscQueue<ProgramSwap> swap_in{4};
  SpscQueue<std::unique_ptr<Automaton>> retired{16};
  SpscQueue<NodeSwap> node_in{16};
  SpscQueue<NodeSwap> prim_retired{64};  // replaced primitives and their entry checks
  SpscQueue<Injection> events_in{16};

  // non-control side, under Engine::mutex_
  const PrimitiveRegistry* registry = nullptr;
  AutomatonOptions options;
  std::vector<std::shared_ptr<const ir::Program>> programs;  // by generation
  const Automaton* latest = nullptr;                         // latest submitted (not owned)
  int latest_generation = 0;
};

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

// ---- the loop ----------------------------------------------------------------------------

void Engine::begin(double duration_s) {
  if (slots_.empty()) throw std::logic_error("Engine: no automaton to run");
  const std::int64_t now = now_ns_.load(std::memory_order_relaxed);
  const double d_ns = duration_s * 1e9;
  end_ns_ = std::isfinite(d_ns) ? now + static_cast<std::int64_t>(std::llround(d_ns))
                                : std::numeric_limits<std::int64_t>::max();
  stop_requested_.store(false, std::memory_order_relaxed);
  begun_ = true;
}

bool Engine::step() {
  if (options_.mode != ClockMode::Simulated)
    throw std::logic_error("Engine::step: simulated mode only");
  if (!begun_) begin(kForever);
  if (over_) return false;
  if (stop_requested_.load(std::memory_order_relaxed)) {
    finish(StopReason::Requested, now_ns_.load(std::memory_order_relaxed));
    return false;
  }
  std::int64_t next = std::numeric_limits<std::int64_t>::max();
  for (const auto& s : slots_) {
    if (!s->ended) next = std::min(next, s->next_ns);
  }
  if (next > end_ns_) {
    now_ns_.store(end_ns_, std::memory_order_relaxed);
    reason_ = StopReason::Duration;
    return false;
  }
  wake(next, monotonic_ns());
  if (sink_) drain_trace();
  return !over_;
}

RunResult Engine::run_for(double duration_s) {
  if (options_.mode == ClockMode::RealTime) {
    start(duration_s);
    return wait();
  }
  if (over_) return wait();
  begin(duration_s);
  while (step()) {
  }
  return wait();
}

void Engine::start(double duration_s) {
  if (options_.mode != ClockMode::RealTime) {
    throw std::logic_error("Engine::start: use run_for in simulated mode");
  }
  if (running()) throw std::logic_error("Engine::start: already running");
  if (control_.joinable()) control_.join();
  if (drainer_.joinable()) drainer_.join();
  if (over_) return;
  begin(duration_s);
  running_.store(true, std::memory_order_release);
  control_ = std::thread([this] { control_thread_main(); });
  if (sink_) {
    drainer_ = std::thread([this] {
      while (running()) {
        drain_trace();
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      }
    });
  }
}

void Engine::control_thread_main() {
  RealtimeReport report =
      enter_realtime(options_.realtime_priority, options_.fifo_priority, options_.lock_memory);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    rt_report_ = std::move(report);
  }
  // Engine time continues from where a previous run stopped; the first deadline is 1 ms away
  // so that it is not already in the past.
  const std::int64_t engine_now = now_ns_.load(std::memory_order_relaxed);
  std::int64_t first = std::numeric_limits<std::int64_t>::max();
  for (const auto& s : slots_) {
    if (!s->ended) first = std::min(first, s->next_ns);
  }
  t0_ns_ = monotonic_ns() + 1'000'000 - std::max(first, engine_now);
  while (!over_) {
    if (stop_requested_.load(std::memory_order_relaxed)) {
      finish(StopReason::Requested, now_ns_.load(std::memory_order_relaxed));
      break;
    }
    std::int64_t next = std::numeric_limits<std::int64_t>::max();
    for (const auto& s : slots_) {
      if (!s->ended) next = std::min(next, s->next_ns);
    }
    if (next > end_ns_) {
      now_ns_.store(end_ns_, std::memory_order_relaxed);
      reason_ = StopReason::Duration;
      break;
    }
    sleep_until_ns(t0_ns_ + next);
    const std::int64_t wall = monotonic_ns();
    wake(wall - t0_ns_, wall);
  }
  running_.store(false, std::memory_order_release);
}

void Engine::request_stop() {
  stop_requested_.store(true, std::memory_order_relaxed);
}

RunResult Engine::wait() {
  if (control_.joinable()) control_.join();
  if (drainer_.joinable()) drainer_.join();
  if (sink_) drain_trace();
  for (auto& s : slots_) {
    std::lock_guard<std::mutex> lock(mutex_);
    reclaim(*s);
  }
  RunResult r;
  r.reason = reason_;
  r.t_end_s = now_s();
  r.wakeups = wakeups_;
  r.fault = fault();
  return r;
}

void Engine::finish(StopReason reason, std::int64_t t_ns) {
  over_ = true;
  reason_ = reason;
  now_ns_.store(t_ns, std::memory_order_relaxed);
}

void Engine::push_trace(const TraceRecord& r) {
  if (!trace_->try_push(r)) {
    trace_dropped_.store(trace_dropped_.load(std::memory_order_relaxed) + 1,
                         std::memory_order_relaxed);
  }
}

void Engine::drain_trace() {
  trace_->drain([this](const TraceRecord& r) { sink_(r); });
}

void Engine::raise_fault(FaultKind kind, int automaton, int node, std::int64_t t_ns,
                         const char* msg) {
  FaultCell& f = *fault_;
  if (f.set.load(std::memory_order_relaxed)) return;
  f.kind = kind;
  f.automaton = automaton;
  f.node = node;
  f.t_ns = t_ns;
  std::snprintf(f.message.data(), f.message.size(), "%s", msg);
  f.set.store(true, std::memory_order_release);
  iface_.safe_stop(static_cast<double>(t_ns) * 1e-9, f.message.data());
  if (sink_) {
    TraceRecord r;
    r.kind = TraceKind::Fault;
    r.automaton = static_cast<std::uint8_t>(std::max(automaton, 0));
    r.node = static_cast<std::int16_t>(node);
    r.t_ns = t_ns;
    push_trace(r);
  }
  finish(StopReason::Fault, t_ns);
}

void Engine::apply_mailboxes(std::size_t index, std::int64_t t_ns) {
  Slot& s = *slots_[index];
  Slot::ProgramSwap ps = std::move(s.deferred);
  s.deferred = {};
  while (ps.automaton != nullptr || s.swap_in.try_pop(ps)) {
    ps.automaton->adopt_desired(s.current->desired());
    if (!s.retired.try_push(std::move(s.current))) {  // not reclaimed yet: retry next cycle
      s.deferred = std::move(ps);
      break;
    }
    s.current = std::move(ps.automaton);
    s.generation = ps.generation;
    s.ended = false;
    s.last_event = -1;
    s.last_event_node = -1;
    if (sink_) {
      TraceRecord r;
      r.kind = TraceKind::Swap;
      r.automaton = static_cast<std::uint8_t>(index);
      r.generation = s.generation;
      r.t_ns = t_ns;
      push_trace(r);
    }
    ps = {};
  }
  Slot::NodeSwap ns;
  while (s.node_in.try_pop(ns)) {
    if (ns.generation == s.generation)
      s.current->exchange_primitive(ns.node, ns.primitive, ns.checks);
    // The replaced (or stale) primitive and checks are freed off the control thread; when that
    // queue is full they are freed here, as a last resort, when `ns` is next reassigned.
    (void)s.prim_retired.try_push(std::move(ns));
  }
}

void Engine::publish_status(Slot& s, std::int64_t t_ns) {
  const std::uint32_t q = s.seq.load(std::memory_order_relaxed);
  s.seq.store(q + 1, std::memory_order_relaxed);
  std::atomic_thread_fence(std::memory_order_release);
  s.st_node.store(s.ended ? ir::kEndNode : s.current->current_node(), std::memory_order_relaxed);
  s.st_generation.store(s.generation, std::memory_order_relaxed);
  s.st_event.store(s.last_event, std::memory_order_relaxed);
  s.st_event_node.store(s.last_event_node, std::memory_order_relaxed);
  s.st_event_t.store(s.last_event_ns, std::memory_order_relaxed);
  s.st_t.store(t_ns, std::memory_order_relaxed);
  s.st_entry.store(s.current->entry_ns(), std::memory_order_relaxed);
  s.st_ended.store(s.ended, std::memory_order_relaxed);
  s.seq.store(q + 2, std::memory_order_release);
}

// One wake-up of the loop: the mailboxes, one sample, every due automaton's cycle, one merged
// command, then the overrun accounting. Each step that can fault returns false after raising it.
void Engine::wake(std::int64_t now_ns, std::int64_t wall_wake) {
  ++wakeups_;
  now_ns_.store(now_ns, std::memory_order_relaxed);
  for (std::size_t a = 0; a < slots_.size(); ++a) apply_mailboxes(a, now_ns);

  bool answered = false;
  if (!sample_interface(now_ns, answered)) return;

  write_.clear_updated();
  bool any_write = false;
  std::fill(due_.begin(), due_.end(), 0);
  std::int64_t wall = wall_wake;
  for (std::size_t a = 0; a < slots_.size(); ++a) {
    const Slot& s = *slots_[a];
    if (s.ended || s.next_ns > now_ns) continue;
    due_[a] = 1;
    if (!run_cycle(a, now_ns, answered, wall, any_write)) return;
  }
  if (any_write && !write_commands(now_ns)) return;
  if (options_.mode == ClockMode::RealTime && !account_overruns(now_ns)) return;

  bool all_ended = true;
  for (const auto& s : slots_) all_ended = all_ended && s->ended;
  if (all_ended) finish(StopReason::AllEnded, now_ns);
}

bool Engine::sample_interface(std::int64_t now_ns, bool& answered) {
  const double now_s = static_cast<double>(now_ns) * 1e-9;
  try {
    iface_.advance_to(now_s);
    answered = iface_.read(now_s, measured_);
  } catch (const std::exception& e) {
    char msg[320];
    std::snprintf(msg, sizeof msg, "interface '%s' threw while sampling: %s",
                  iface_.info().name.c_str(), e.what());
    raise_fault(FaultKind::InterfaceThrew, -1, -1, now_ns, msg);
    return false;
  }
  if (answered) {
    miss_streak_ = 0;
    return true;
  }
  if (miss_streak_++ == 0) miss_since_ns_ = now_ns;
  if (options_.interface_miss_limit > 0 && miss_streak_ >= options_.interface_miss_limit) {
    char msg[320];
    std::snprintf(msg, sizeof msg,
                  "interface '%s' (backend %s) stopped answering: %d consecutive cycles "
                  "without a sample since t=%.6f s",
                  iface_.info().name.c_str(), iface_.info().backend.c_str(), miss_streak_,
                  static_cast<double>(miss_since_ns_) * 1e-9);
    raise_fault(FaultKind::InterfaceTimeout, -1, -1, now_ns, msg);
    return false;
  }
  return true;
}

/// Wake-up latency after the deadline, and the period between two wake-ups of the slot.
void Engine::record_timing(Slot& s, std::int64_t now_ns) {
  s.latency.record(now_ns - s.next_ns);
  if (s.prev_wake_ns >= 0) {
    const std::int64_t period = now_ns - s.prev_wake_ns;
    s.period_sum.store(s.period_sum.load(std::memory_order_relaxed) + period,
                       std::memory_order_relaxed);
    s.period_count.store(s.period_count.load(std::memory_order_relaxed) + 1,
                         std::memory_order_relaxed);
    if (period < s.period_min.load(std::memory_order_relaxed))
      s.period_min.store(period, std::memory_order_relaxed);
    if (period > s.period_max.load(std::memory_order_relaxed))
      s.period_max.store(period, std::memory_order_relaxed);
  }
  s.prev_wake_ns = now_ns;
}

bool Engine::run_cycle(std::size_t a, std::int64_t now_ns, bool answered, std::int64_t& wall,
                       bool& any_write) {
  Slot& s = *slots_[a];
  const std::int64_t deadline = s.next_ns;
  record_timing(s, now_ns);

  int injected = kNoEvent;
  bool injected_unknown = false;
  Slot::Injection inj;
  if (s.events_in.try_pop(inj)) {
    injected = s.current->find_event(inj.name.data());
    injected_unknown = injected == kNoEvent;
  }
  CycleOutcome out;
  const int node_before = s.current->current_node();
  if (answered) out = s.current->cycle(deadline, measured_, injected);
  s.cycles.store(s.cycles.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  if (out.result == CycleResult::Fault) {
    raise_fault(s.current->fault_kind(), static_cast<int>(a), out.from, deadline,
                s.current->fault_message());
    return false;
  }
  any_write = merge_commands(s, static_cast<double>(now_ns) * 1e-9) || any_write;
  if (out.result != CycleResult::Continue) {
    s.last_event = out.event;
    s.last_event_node = out.from;
    s.last_event_ns = deadline;
    if (out.result == CycleResult::End) s.ended = true;
  }
  std::int64_t cycle_end_wall = -1;
  if (sink_) {
    trace_events(a, out, node_before, injected_unknown, deadline);
    if (options_.trace_cycles) cycle_end_wall = trace_cycle(a, now_ns, deadline, wall);
  }
  const std::int64_t end_wall = cycle_end_wall >= 0 ? cycle_end_wall : monotonic_ns();
  s.exec.record(end_wall - wall);
  wall = end_wall;
  s.next_ns = deadline + s.period_ns;
  publish_status(s, deadline);
  return true;
}

/// Copies the channels the slot's automaton owns and updated into the merged command.
bool Engine::merge_commands(const Slot& s, double now_s) {
  bool any = false;
  const State& d = s.current->desired();
  for (const int c : s.current->owned_channels()) {
    if (!d.updated(c)) continue;
    for (int i = 0; i < d.size(c); ++i) write_.at(c, i) = d.at(c, i);
    write_.set_updated(c, true);
    write_.set_stamp(c, now_s);
    any = true;
  }
  return any;
}

/// The trace records of an ignored injection and of the cycle's event, if any.
void Engine::trace_events(std::size_t a, const CycleOutcome& out, int node_before,
                          bool injected_unknown, std::int64_t deadline) {
  const Slot& s = *slots_[a];
  if (injected_unknown) {
    TraceRecord r;
    r.kind = TraceKind::Ignored;
    r.automaton = static_cast<std::uint8_t>(a);
    r.node = static_cast<std::int16_t>(node_before);
    r.generation = s.generation;
    r.t_ns = deadline;
    push_trace(r);
  }
  if (out.result != CycleResult::Transition && out.result != CycleResult::Ignored &&
      out.result != CycleResult::End)
    return;
  TraceRecord r;
  r.kind = out.result == CycleResult::Transition ? TraceKind::Transition
           : out.result == CycleResult::End      ? TraceKind::End
                                                 : TraceKind::Ignored;
  r.automaton = static_cast<std::uint8_t>(a);
  r.node = static_cast<std::int16_t>(out.from);
  r.event = static_cast<std::int16_t>(out.event);
  r.target = static_cast<std::int16_t>(out.to);
  r.generation = s.generation;
  r.t_ns = deadline;
  push_trace(r);
}

/// The cycle record, written in place into the ring (only the values in use are copied):
/// measured channels, the automaton's desired channels, then the interface's probe columns.
/// Returns the wall time at which the cycle's work ended (its execution time ends there).
std::int64_t Engine::trace_cycle(std::size_t a, std::int64_t now_ns, std::int64_t deadline,
                                 std::int64_t wall) {
  const Slot& s = *slots_[a];
  const State& d = s.current->desired();
  std::int64_t cycle_end_wall = -1;
  const bool pushed = trace_->try_emplace([&](TraceRecord& r) {
    r.kind = TraceKind::Cycle;
    r.automaton = static_cast<std::uint8_t>(a);
    r.node = static_cast<std::int16_t>(s.current->current_node());
    r.event = -1;
    r.target = -1;
    r.generation = s.generation;
    r.t_ns = deadline;
    r.latency_ns = static_cast<std::int32_t>(std::min<std::int64_t>(now_ns - deadline, INT32_MAX));
    int k = 0;
    const std::array<const State*, 2> sources{&measured_, &d};
    for (const State* st : sources) {
      for (int c = 0; c < st->channel_count(); ++c) {
        for (int i = 0; i < st->size(c) && k < kTraceValues; ++i) {
          r.values[static_cast<std::size_t>(k++)] = st->at(c, i);
        }
      }
    }
    const std::size_t probes = iface_.info().probe_columns.size();
    if (probes > 0 && k < kTraceValues) {
      iface_.probe(std::span<double>(
          r.values.data() + k,
          std::min<std::size_t>(probes, static_cast<std::size_t>(kTraceValues - k))));
      k = std::min(k + static_cast<int>(probes), kTraceValues);
    }
    // The model variables as the cycle left them (model primitives integrate them, C++
    // primitives expose theirs there): a copy from the automaton's fixed vector.
    const std::span<const double> x = std::as_const(*s.current).model_state();
    const int m = std::min(static_cast<int>(x.size()), kTraceValues - k);
    std::copy_n(x.data(), m, r.values.data() + k);
    r.model_count = static_cast<std::uint16_t>(m);
    r.value_count = static_cast<std::uint16_t>(k + m);
    cycle_end_wall = monotonic_ns();
    r.exec_ns = static_cast<std::int32_t>(std::min<std::int64_t>(cycle_end_wall - wall, INT32_MAX));
  });
  if (!pushed) {
    trace_dropped_.store(trace_dropped_.load(std::memory_order_relaxed) + 1,
                         std::memory_order_relaxed);
  }
  return cycle_end_wall;
}

bool Engine::write_commands(std::int64_t now_ns) {
  try {
    iface_.write(static_cast<double>(now_ns) * 1e-9, write_);
  } catch (const std::exception& e) {
    char msg[320];
    std::snprintf(msg, sizeof msg, "interface '%s' threw while commanding: %s",
                  iface_.info().name.c_str(), e.what());
    raise_fault(FaultKind::InterfaceThrew, -1, -1, now_ns, msg);
    return false;
  }
  return true;
}

// Overruns: in real time, a cycle that ends after its next deadline. Missed deadlines are
// skipped (the next cycle runs at the next deadline still ahead), never run in a burst.
bool Engine::account_overruns(std::int64_t now_ns) {
  const std::int64_t end = monotonic_ns() - t0_ns_;
  for (std::size_t a = 0; a < slots_.size(); ++a) {
    if (due_[a] == 0) continue;
    Slot& s = *slots_[a];
    if (end <= s.next_ns) {
      s.streak = 0;
      continue;
    }
    s.overruns.store(s.overruns.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
    ++s.streak;
    if (s.streak > s.max_streak.load(std::memory_order_relaxed))
      s.max_streak.store(s.streak, std::memory_order_relaxed);
    const std::int64_t late_ns = end - s.next_ns;
    const std::int64_t skip = late_ns / s.period_ns + 1;
    s.next_ns += skip * s.period_ns;
    s.missed.store(s.missed.load(std::memory_order_relaxed) + static_cast<std::uint64_t>(skip),
                   std::memory_order_relaxed);
    if (options_.overrun_streak_limit > 0 &&
        s.streak >= static_cast<std::uint64_t>(options_.overrun_streak_limit)) {
      char msg[320];
      std::snprintf(msg, sizeof msg,
                    "automaton '%s' overran its %.3f ms period %llu times in a row (last "
                    "cycle ended %.3f ms after its deadline)",
                    s.current->options().name.c_str(), static_cast<double>(s.period_ns) * 1e-6,
                    static_cast<unsigned long long>(s.streak), static_cast<double>(late_ns) * 1e-6);
      raise_fault(FaultKind::OverrunStreak, static_cast<int>(a), s.current->current_node(), now_ns,
                  msg);
      return false;
    }
  }
  return true;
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
    if (st.node == ir::kEndNode || (st.node >= 0 && st.node < static_cast<int>(p.nodes.size()))) {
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

// ---- reconfiguration ----------------------------------------------------------------------

void Engine::reclaim(Slot& s) {
  std::unique_ptr<Automaton> a;
  while (s.retired.try_pop(a)) a.reset();
  Slot::NodeSwap p;
  while (s.prim_retired.try_pop(p)) p = {};
}

void Engine::swap_program(int a, std::shared_ptr<const ir::Program> program,
                          std::shared_ptr<const VerifiedBounds> bounds) {
  std::lock_guard<std::mutex> lock(mutex_);
  Slot& s = *slots_.at(static_cast<std::size_t>(a));
  reclaim(s);
  AutomatonOptions options = s.options;
  options.verified_bounds = std::move(bounds);
  auto automaton = std::make_unique<Automaton>(program, options, *s.registry, iface_.info());
  attach_monitor(*automaton);
  for (std::size_t b = 0; b < slots_.size(); ++b) {
    if (static_cast<int>(b) == a) continue;
    for (int c = 0; c < write_.channel_count(); ++c) {
      if (automaton->owns(c) && slots_[b]->latest->owns(c)) {
        throw BindError("swap_program: the new program of automaton '" + s.options.name +
                        "' drives channel '" +
                        iface_.info().command[static_cast<std::size_t>(c)].name +
                        "', which another automaton drives");
      }
    }
  }
  if (automaton->period_ns() != s.period_ns) {
    throw BindError("swap_program: the new program runs at " +
                    std::to_string(automaton->rate_hz()) +
                    " Hz; a swap keeps the automaton's rate");
  }
  const int generation = s.latest_generation + 1;
  const Automaton* raw = automaton.get();
  if (!s.swap_in.try_push(Slot::ProgramSwap{std::move(automaton), generation})) {
    throw std::runtime_error("swap_program: earlier swaps are still pending");
  }
  s.latest = raw;
  s.latest_generation = generation;
  s.programs.push_back(std::move(program));
}

void Engine::swap_node(int a, const ir::Node& replacement) {
  std::lock_guard<std::mutex> lock(mutex_);
  Slot& s = *slots_.at(static_cast<std::size_t>(a));
  reclaim(s);
  const ir::Program& base = s.latest->program();
  auto index = base.find_node(replacement.name);
  if (!index || *index < 0) {
    throw BindError("swap_node: automaton '" + s.options.name + "' has no node '" +
                    replacement.name + "'");
  }
  const ir::Node& old = base.nodes[static_cast<std::size_t>(*index)];
  if (old.type != replacement.type || old.type_index != replacement.type_index) {
    throw BindError("swap_node: node '" + old.name + "' is of type '" + old.type +
                    "'; a node swap keeps the type (got '" + replacement.type + "')");
  }
  if (old.transitions.size() != replacement.transitions.size()) {
    throw BindError("swap_node: node '" + old.name + "': a node swap keeps the transitions");
  }
  for (std::size_t t = 0; t < old.transitions.size(); ++t) {
    if (old.transitions[t].event != replacement.transitions[t].event ||
        old.transitions[t].target != replacement.transitions[t].target) {
      throw BindError("swap_node: node '" + old.name + "': a node swap keeps the transitions");
    }
  }
  ir::Program modified = base;
  modified.nodes[static_cast<std::size_t>(*index)] = replacement;
  // The primitive and the entry-range checks both from the replacement: a swap that changes a
  // parameter in a range bound (folded into it) is checked against the new bound.
  Slot::NodeSwap request{s.latest->bind_node(modified, *index),
                         s.latest->entry_checks(modified, *index), *index, s.latest_generation};
  if (!s.node_in.try_push(std::move(request))) {
    throw std::runtime_error("swap_node: earlier node swaps are still pending");
  }
}

bool Engine::inject_event(int a, const std::string& event) {
  std::lock_guard<std::mutex> lock(mutex_);
  Slot& s = *slots_.at(static_cast<std::size_t>(a));
  Slot::Injection inj;
  if (event.size() >= inj.name.size()) return false;
  std::memcpy(inj.name.data(), event.c_str(), event.size() + 1);
  return s.events_in.try_push(inj);
}

}  // namespace mmca::runtime
