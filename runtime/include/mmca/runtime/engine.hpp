// The MMCA engine: runs one or more bound automata at fixed rates against one interface.
//
// Scheduling. Every automaton has its own period and absolute deadlines t_k = k * period. The
// control loop sleeps until the earliest pending deadline (clock_nanosleep(CLOCK_MONOTONIC,
// TIMER_ABSTIME) in real time; no sleep at all in simulated time, where the engine clock jumps
// from deadline to deadline in lock-step with the simulator), samples the interface once, runs
// every automaton that is due, and writes the merged desired state once. Each automaton drives
// its own command channels (two automata never share one).
//
// Statistics per automaton: wake-up latency after the deadline (jitter p50/p99/max), execution
// time, period, overruns (a cycle finishing after its next deadline; the missed deadlines are
// skipped, never run in a burst).
//
// Reconfiguration (swap_program, swap_node, inject_event) is prepared on the caller's thread and
// handed to the control thread through lock-free SPSC mailboxes; it takes effect at the next
// cycle boundary, and replaced objects are handed back and freed off the control thread.
//
// Faults (fault.hpp) end the run with the interface's safe stop. The trace (trace.hpp) has a
// record for every cycle and every transition.
#pragma once

#include <atomic>
#include <cstdint>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "mmca/ir/ir.hpp"
#include "mmca/runtime/automaton.hpp"
#include "mmca/runtime/fault.hpp"
#include "mmca/runtime/interface.hpp"
#include "mmca/runtime/realtime.hpp"
#include "mmca/runtime/registry.hpp"
#include "mmca/runtime/spsc.hpp"
#include "mmca/runtime/stats.hpp"
#include "mmca/runtime/trace.hpp"

namespace mmca::runtime {

enum class ClockMode : std::uint8_t {
  Simulated,  // no sleeping: the engine clock advances from deadline to deadline
  RealTime,   // absolute-deadline sleeps on a dedicated control thread
};

struct EngineOptions {
  ClockMode mode = ClockMode::Simulated;
  bool realtime_priority = true;  // try SCHED_FIFO for the control thread (RealTime)
  int fifo_priority = 80;
  bool lock_memory = true;        // try mlockall (RealTime)
  int overrun_streak_limit = 10;  // this many consecutive overruns is a fault (0: never)
  int interface_miss_limit = 5;   // this many consecutive unanswered reads is a fault (0: never)
  std::size_t trace_capacity = 1u << 15;  // records in the ring (RealTime drains it every 5 ms)
  bool trace_cycles = true;               // a record per cycle (transitions always)
  /// Check every node's invariant on the measured state each cycle (monitor.hpp); leaving it
  /// is a MonitorViolation fault; with AutomatonOptions::verified_bounds also the reachability
  /// bounds. Swapped-in programs are monitored too. `mmca run` turns this on for every backend
  /// but sim.
  bool monitors = false;
};

enum class StopReason : std::uint8_t { AllEnded, Duration, Requested, Fault };
const char* stop_reason_name(StopReason reason);

struct RunResult {
  StopReason reason = StopReason::Duration;
  double t_end_s = 0.0;  // engine time when the run stopped
  std::uint64_t wakeups = 0;
  std::optional<Fault> fault;
};

/// What an automaton is doing (a consistent snapshot).
struct AutomatonStatus {
  int generation = 0;     // 0 for the program given to add(), +1 per applied swap_program
  int node = -1;          // -1 before the first cycle, ir::kEndNode (also -1) after End
  std::string node_name;  // "" before the first cycle; after a fault the node it stopped in
  double t_s = 0.0;       // deadline of its last cycle
  double time_in_node_s = 0.0;
  int last_event = -1;  // -1: none yet
  std::string last_event_name;
  int last_event_node = -1;  // the node the event was reported in
  double last_event_t_s = 0.0;
  bool ended = false;
  std::uint64_t cycles = 0;
};

class Engine {
 public:
  static constexpr double kForever = std::numeric_limits<double>::infinity();

  /// The interface must outlive the engine.
  explicit Engine(Interface& iface, EngineOptions options = {});
  ~Engine();
  Engine(const Engine&) = delete;
  Engine& operator=(const Engine&) = delete;

  /// Binds `program` as a new automaton (before the first run). Returns its index. Throws
  /// BindError; std::logic_error once running. `registry` must outlive the engine.
  int add(std::shared_ptr<const ir::Program> program, AutomatonOptions options = {},
          const PrimitiveRegistry& registry = global_primitives());
  int automaton_count() const { return static_cast<int>(slots_.size()); }

  /// Receives every trace record (on a non-real-time thread in RealTime mode).
  void set_trace_sink(TraceSink sink);
  /// Names of TraceRecord::values of cycle records of automaton `a`: the sensor channels
  /// ("arm[0]"...), the automaton's desired command channels ("desired.arm[0]"...), then the
  /// interface's probe columns.
  std::vector<std::string> trace_columns() const;
  /// Names of the model-variable values that follow them in the cycle records of automaton `a`
  /// running program `generation` (-1: the latest): "model.NAME" per Program::variables, as
  /// many as fit in kTraceValues.
  std::vector<std::string> model_columns(int a, int generation = -1) const;

  // ---- running -----------------------------------------------------------------------------
  /// Runs for `duration_s` of engine time (from where the last run stopped) or until every
  /// automaton reached End, a fault, or request_stop(). Blocks.
  RunResult run_for(double duration_s);
  /// RealTime: starts the control thread and returns. Simulated: same as run_for on this
  /// thread would be, so use run_for (start throws std::logic_error in Simulated mode).
  void start(double duration_s = kForever);
  void request_stop();
  RunResult wait();
  bool running() const { return running_.load(std::memory_order_acquire); }
  /// Simulated mode: one wake-up of the loop (the earliest due deadline). False when the run
  /// is over (duration reached, all ended, fault, stop). For tests and benchmarks.
  bool step();
  /// Engine time of the last wake-up, s.
  double now_s() const {
    return static_cast<double>(now_ns_.load(std::memory_order_relaxed)) * 1e-9;
  }

  // ---- access functions (any thread) --------------------------------------------------------
  AutomatonStatus status(int a) const;
  CycleStats stats(int a) const;
  RealtimeReport realtime_report() const;
  std::optional<Fault> fault() const;
  std::uint64_t trace_dropped() const { return trace_dropped_.load(std::memory_order_relaxed); }
  /// The program of automaton `a` at `generation` (-1: the latest submitted).
  std::shared_ptr<const ir::Program> program(int a, int generation = -1) const;

  // ---- reconfiguration (any non-control thread; applied at the next cycle boundary) ---------
  /// Replaces automaton `a` by `program`, entered at its initial node; the commanded values are
  /// carried over so the robot holds. With EngineOptions::monitors the new program is
  /// monitored too: its own invariants and `bounds` (its certificate's; null: invariants only).
  /// Throws BindError (nothing changes then).
  void swap_program(int a, std::shared_ptr<const ir::Program> program,
                    std::shared_ptr<const VerifiedBounds> bounds = nullptr);
  /// Replaces the node with replacement.name (same type, events and transitions; new
  /// parameters, e.g. from a recompiled spec). An active node is re-entered. Throws BindError.
  void swap_node(int a, const ir::Node& replacement);
  /// Reports `event` to automaton `a` at its next cycle (a sensor-driven event); ignored, and
  /// traced as such, when the node then active does not declare it. False if the mailbox is full.
  bool inject_event(int a, const std::string& event);

 private:
  struct Slot;
  struct FaultCell;
  void attach_monitor(Automaton& automaton) const;
  void begin(double duration_s);
  std::int64_t next_deadline() const;
  bool next_wake(std::int64_t& next);
  void wake(std::int64_t now_ns, std::int64_t wall_ns);
  // the steps of a wake-up (each returns false when it raised a fault)
  bool sample_interface(std::int64_t now_ns, bool& answered);
  bool run_cycle(std::size_t a, std::int64_t now_ns, bool answered, std::int64_t& wall,
                 bool& any_write);
  void record_timing(Slot& s, std::int64_t now_ns);
  bool merge_commands(const Slot& s, double now_s);
  void trace_events(std::size_t a, const CycleOutcome& out, int node_before, bool injected_unknown,
                    std::int64_t deadline);
  std::int64_t trace_cycle(std::size_t a, std::int64_t now_ns, std::int64_t deadline,
                           std::int64_t wall);
  bool write_commands(std::int64_t now_ns);
  bool account_overruns(std::int64_t now_ns);
  void raise_fault(FaultKind kind, int automaton, int node, std::int64_t t_ns, const char* msg);
  void apply_mailboxes(std::size_t index, std::int64_t t_ns);
  void publish_status(Slot& s, std::int64_t t_ns);
  void finish(StopReason reason, std::int64_t t_ns);
  void drain_trace();
  void reclaim(Slot& s);
  void push_trace(const TraceRecord& r);
  void control_thread_main();
  void check_running_for_add() const;

  Interface& iface_;
  EngineOptions options_;
  std::vector<std::unique_ptr<Slot>> slots_;
  std::vector<char> due_;  // per automaton: ran in the current wake-up
  State measured_;
  State write_;
  TraceSink sink_;
  std::unique_ptr<SpscQueue<TraceRecord>> trace_;
  std::vector<std::string> columns_;
  std::unique_ptr<FaultCell> fault_;

  // run state (control thread while running)
  bool begun_ = false;
  bool over_ = false;
  std::int64_t end_ns_ = 0;
  std::int64_t t0_ns_ = 0;  // RealTime: monotonic time of engine time 0
  int miss_streak_ = 0;
  std::int64_t miss_since_ns_ = 0;
  std::uint64_t wakeups_ = 0;
  StopReason reason_ = StopReason::Duration;
  std::atomic<std::int64_t> now_ns_{0};
  std::atomic<bool> stop_requested_{false};
  std::atomic<bool> running_{false};
  std::atomic<std::uint64_t> trace_dropped_{0};
  RealtimeReport rt_report_;
  std::thread control_;
  std::thread drainer_;
  mutable std::mutex mutex_;  // non-control side: reconfiguration, programs, realtime report
};

}  // namespace mmca::runtime
