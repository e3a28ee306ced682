// One wake-up of the control loop and its steps. Control thread; nothing here allocates.
#include "mmca/runtime/engine.hpp"

#include <algorithm>
#include <array>
#include <cstdio>
#include <span>
#include <utility>

#include "engine_slot.hpp"

namespace mmca::runtime {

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
    publish_status(s, deadline);  // the node it stopped in (also a first entry that failed)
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

}  // namespace mmca::runtime
