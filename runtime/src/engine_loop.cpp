// Running and stopping: the simulated and real-time loops around Engine::wake, the trace
// ring and the fault that ends a run.
#include "mmca/runtime/engine.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <thread>

#include "engine_slot.hpp"

namespace mmca::runtime {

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

// The earliest deadline of an automaton that has not ended (INT64_MAX: none).
std::int64_t Engine::next_deadline() const {
  std::int64_t next = std::numeric_limits<std::int64_t>::max();
  for (const auto& s : slots_) {
    if (!s->ended) next = std::min(next, s->next_ns);
  }
  return next;
}

// The deadline of the next wake-up into `next`; false when the run stops instead: a stop was
// requested (StopReason::Requested), or the deadline lies past the run's end (Duration, the
// engine clock at the end).
bool Engine::next_wake(std::int64_t& next) {
  if (stop_requested_.load(std::memory_order_relaxed)) {
    finish(StopReason::Requested, now_ns_.load(std::memory_order_relaxed));
    return false;
  }
  next = next_deadline();
  if (next > end_ns_) {
    now_ns_.store(end_ns_, std::memory_order_relaxed);
    reason_ = StopReason::Duration;
    return false;
  }
  return true;
}

bool Engine::step() {
  if (options_.mode != ClockMode::Simulated)
    throw std::logic_error("Engine::step: simulated mode only");
  if (!begun_) begin(kForever);
  if (over_) return false;
  std::int64_t next = 0;
  if (!next_wake(next)) return false;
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
  t0_ns_ = monotonic_ns() + 1'000'000 - std::max(next_deadline(), engine_now);
  while (!over_) {
    std::int64_t next = 0;
    if (!next_wake(next)) break;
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

}  // namespace mmca::runtime
