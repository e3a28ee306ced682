// One bound automaton: an IR program whose nodes each have a primitive (a registered C++ type
// checked against its contract, or the generic model primitive), the transition table, the
// continuous model state and the desired state it produces. The engine calls cycle() once per
// period; binding (the constructor) happens outside the control thread and may throw BindError.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "mmca/ir/ir.hpp"
#include "mmca/runtime/fault.hpp"
#include "mmca/runtime/interface.hpp"
#include "mmca/runtime/primitive.hpp"
#include "mmca/runtime/registry.hpp"

namespace mmca::runtime {

struct VerifiedBounds;  // monitor.hpp
class Monitor;

struct AutomatonOptions {
  std::string name;      // for messages; defaults to the spec's file name
  double rate_hz = 0.0;  // 0: the fastest declared channel rate of the spec, or 100 Hz
  /// Command channels this automaton drives (names); empty: every channel its spec declares.
  std::vector<std::string> channels;
  int model_substeps = 4;  // RK4 steps per cycle for model primitives
  /// Initial values of model variables by name (SI); others start at the VERIFY INIT value
  /// (the midpoint of an INIT range), else at 0 clamped into the declared range.
  std::map<std::string, double> initial_values;
  /// Free-form options handed to C++ primitive factories (BindContext::option).
  std::map<std::string, std::string> primitive_options;
  /// Reachability bounds from the program's certificate, checked by the runtime monitor
  /// (EngineOptions::monitors) with the invariants; null: invariants only. They belong to one
  /// program: Engine::swap_program does not carry them over to the next.
  std::shared_ptr<const VerifiedBounds> verified_bounds;
};

/// Transition-table entry for an event with no TRANSITION in the node.
inline constexpr int kUnmapped = -2;
/// Transition-table entry for a fault event (FAULT EVENT) with no TRANSITION in the node: when
/// it is raised the automaton takes the fault stop (FaultKind::FaultEvent, language.md 5.6).
inline constexpr int kFaultStop = -3;

enum class CycleResult : std::uint8_t { Continue, Transition, Ignored, End, Fault };

struct CycleOutcome {
  CycleResult result = CycleResult::Continue;
  int from = -1;   // node the cycle started in
  int event = -1;  // event index (Transition, Ignored, End)
  int to = -1;     // target node (Transition), kEndNode (End)
};

class Automaton {
 public:
  /// Binds every node. Throws BindError (with the source location) when a type is unknown, a
  /// C++ type does not match its declaration, the spec's interface does not match `iface`, or a
  /// channel in options.channels is not declared.
  Automaton(std::shared_ptr<const ir::Program> program, AutomatonOptions options,
            const PrimitiveRegistry& registry, const InterfaceInfo& iface);
  ~Automaton();
  Automaton(const Automaton&) = delete;
  /// The rate a program runs at: options.rate_hz, else the spec's fastest channel, else
  /// ir::kDefaultCycleRateHz (ir::cycle_rate_hz, the rule the analyses use too).
  static double cycle_rate_hz(const ir::Program& program, const AutomatonOptions& options);
  Automaton& operator=(const Automaton&) = delete;

  /// Builds the primitive of node `node` as it appears in `program` (same layout as this
  /// automaton's: used to swap a node's parameters). Throws BindError.
  std::unique_ptr<Primitive> bind_node(const ir::Program& program, int node) const;

  /// One `ENTRY x IN [lo, hi]` of a node, compiled: the runtime checks the exposed x against
  /// [lo, hi] (on the state before entry) after enter().
  struct EntryRangeCheck {
    int var = -1;
    ir::CompiledExpr lo, hi;
  };
  using EntryChecks = std::vector<EntryRangeCheck>;
  /// The entry-range checks of node `node` as it appears in `program` (its bounds folded with
  /// that node's parameter values: a node swap brings its own). Throws BindError.
  EntryChecks entry_checks(const ir::Program& program, int node) const;

  // ---- control thread ----------------------------------------------------------------------
  /// One control cycle at engine time t_ns (the deadline): on the first cycle enter the initial
  /// node; else ask jump() (or take an injected event) and take the transition; then
  /// desired_state(). Never throws: a primitive's exception or a non-finite desired value gives
  /// CycleResult::Fault with fault_kind()/fault_message().
  CycleOutcome cycle(std::int64_t t_ns, const State& measured, int injected_event = kNoEvent);
  /// Index of `event` among the current node's events, or kNoEvent (no allocation).
  int find_event(const char* event) const;
  /// Replaces node `node`'s primitive by `replacement` and its entry-range checks by `checks`
  /// (the old ones are returned through both, to be freed off the control thread). If the node
  /// is active it is re-entered at the next cycle. No allocation.
  void exchange_primitive(int node, std::unique_ptr<Primitive>& replacement, EntryChecks& checks);
  /// Carries over the commanded values of a previous automaton (so that a swap holds the robot).
  void adopt_desired(const State& previous);

  // ---- inspection --------------------------------------------------------------------------
  const ir::Program& program() const { return *program_; }
  const std::shared_ptr<const ir::Program>& program_ptr() const { return program_; }
  const AutomatonOptions& options() const { return options_; }
  double rate_hz() const { return rate_hz_; }
  std::int64_t period_ns() const { return period_ns_; }
  /// owns(c): command channel c is driven by this automaton.
  bool owns(int c) const { return owned_[static_cast<std::size_t>(c)]; }
  /// The command channels it drives, ascending.
  std::span<const int> owned_channels() const { return owned_list_; }
  const State& desired() const { return desired_; }
  int current_node() const { return node_; }
  std::int64_t entry_ns() const { return entry_ns_; }
  bool started() const { return started_; }
  bool ended() const { return ended_; }
  std::span<double> model_state() { return x_; }
  std::span<const double> model_state() const { return x_; }
  /// The transition target of (node, event): a node index, ir::kEndNode, kUnmapped or
  /// kFaultStop.
  int target(int node, int event) const;
  /// Engine time of the first cycle (valid once started()).
  std::int64_t start_ns() const { return start_ns_; }
  /// The runtime monitor of this program (null: not monitored). Attached before the automaton
  /// is handed to the control thread, so it travels and retires with its program.
  void attach_monitor(std::unique_ptr<Monitor> monitor);
  const Monitor* monitor() const { return monitor_.get(); }
  FaultKind fault_kind() const { return fault_kind_; }
  const char* fault_message() const { return fault_message_.data(); }

 private:
  void set_fault(FaultKind kind, const char* fmt, ...) __attribute__((format(printf, 3, 4)));
  /// enter() of the current node, then the check that every `ENTRY x IN [lo, hi]` of it holds
  /// (bounds on the state before entry): a model primitive chooses inside, a C++ primitive
  /// exposes what it measured; outside (or an empty range) is an EntryRange fault. False then.
  bool enter_node(const Context& ctx);
  // the steps of the constructor and of cycle() (automaton.cpp)
  void own_channels(const std::vector<int>& declared);
  void mark_due(Context& ctx, std::int64_t t_ns);
  bool decide_node(Context& ctx, std::int64_t t_ns, int injected_event, CycleOutcome& out,
                   const char*& phase);
  enum class Taken : std::uint8_t { Stop, Stay, Enter };
  Taken take_event(int event, CycleOutcome& out);
  bool monitor_holds(std::int64_t t_ns, const State& measured);
  void check_desired(CycleOutcome& out);
  /// `out` as a Fault outcome of the current node.
  CycleOutcome fault_outcome(CycleOutcome out) const;

  std::shared_ptr<const ir::Program> program_;
  AutomatonOptions options_;
  const InterfaceInfo* iface_ = nullptr;
  const PrimitiveRegistry* registry_ = nullptr;
  double rate_hz_ = 100.0;
  std::int64_t period_ns_ = 10'000'000;
  std::array<bool, kMaxChannels> owned_{};
  std::vector<int> owned_list_;                                 // owned channel indices
  std::vector<int> foreign_list_;                               // the others
  std::array<std::int64_t, kMaxChannels> channel_period_ns_{};  // 0: every cycle
  std::array<std::int64_t, kMaxChannels> next_due_ns_{};
  std::vector<std::unique_ptr<Primitive>> primitives_;
  std::vector<std::vector<int>> table_;  // [node][event] -> target
  std::vector<double> x_;
  std::vector<EntryChecks> entry_ranges_;  // per node
  std::vector<double> pre_x_;              // x_ before enter() (same size)
  State desired_;
  int node_ = -1;
  std::int64_t entry_ns_ = 0;
  std::int64_t start_ns_ = 0;
  std::unique_ptr<Monitor> monitor_;
  std::uint64_t cycles_ = 0;
  bool started_ = false;
  bool reenter_ = false;
  bool ended_ = false;
  FaultKind fault_kind_ = FaultKind::None;
  std::array<char, 320> fault_message_{};
};

}  // namespace mmca::runtime
