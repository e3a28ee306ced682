// The MMCA intermediate representation: one compiled hybrid automaton.
//
// This is what the compiler produces and what the analyses and the runtime read; nothing past
// the compiler re-parses source. It is the automaton (Q, X, I, f, E) of the seed paper:
//   Q  Program::nodes (plus the terminal End, index kEndNode),
//   X  Program::variables (the union of the model VARs of all nodes' types),
//   I  Program::initial_node with Verify::init,
//   f  Node::flows (a variable with no flow in a node keeps its value: x' = 0),
//   E  Node::transitions with the guards of Node::events.
// Parameters are folded: every expression is in SI with its dimension, every object keeps its
// source location. The JSON form (ir_json.hpp) is versioned and documented in docs/ir.md.
#pragma once

#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "mmca/ir/expr.hpp"
#include "mmca/ir/source.hpp"
#include "mmca/ir/units.hpp"

namespace mmca::ir {

/// The version the writer produces and the only one the reader reads (an IR of another version
/// is recompiled from its spec). Version 2: n-ary `+ * AND OR min max` (a chain of the source
/// is one node), the depth limit kMaxExprDepth, and fault events (`fault_events` of a type,
/// `fault` of a node's event).
inline constexpr int kSchemaVersion = 2;
/// Transition target index of the reserved terminal node `End`.
inline constexpr int kEndNode = -1;

struct Range {
  double lo = 0.0;  // SI
  double hi = 0.0;  // SI
  friend bool operator==(const Range&, const Range&) = default;
};

// ---- interface ------------------------------------------------------------------------------

struct Channel {
  std::string name;        // "arm"
  int size = 0;            // 6
  std::vector<Dim> units;  // one per element (a single unit is repeated)
  double rate_hz = 0.0;    // update rate of the channel
  SourceLoc loc;
  friend bool operator==(const Channel&, const Channel&) = default;
};

struct Interface {
  std::string name;  // "Puma560_XR4000"
  std::vector<Channel> channels;
  SourceLoc loc;
  /// The fastest channel rate: the rate at which a sampled runtime evaluates guards.
  double max_rate_hz() const;
  friend bool operator==(const Interface&, const Interface&) = default;
};

// ---- primitive contracts ----------------------------------------------------------------------

enum class ParamKind { Quantity, Symbol, Int, Bool };
/// The IR's (and the Python module's) name of a kind: "quantity", "symbol", "int", "bool".
const char* param_kind_name(ParamKind kind);
/// How a PARAM declaration spells the kind: "a quantity", "SYMBOL", "INT", "BOOL".
const char* param_kind_keyword(ParamKind kind);
/// The kind named `name` (param_kind_name), if any.
std::optional<ParamKind> param_kind_from_name(std::string_view name);

/// A declared parameter of a primitive type (PARAM).
struct ParamDecl {
  std::string name;
  ParamKind kind = ParamKind::Quantity;
  Dim dim;                     // Quantity only
  std::optional<Range> range;  // SI
  bool has_default = false;
  SourceLoc loc;
  friend bool operator==(const ParamDecl&, const ParamDecl&) = default;
};

/// The contract of a primitive type: what the runtime checks a C++ implementation against.
struct PrimitiveType {
  std::string name;
  std::vector<ParamDecl> params;
  std::vector<std::string> events;  // declaration order = the integer jumpTo() returns
  bool has_model = false;           // declares VAR/FLOW/EVENT WHEN...: a model primitive can run it
  SourceLoc loc;
  /// The events declared `FAULT EVENT`, a subset of `events` in their order: unmapped in a node,
  /// such an event stops the automaton on the fault path (language.md 5.6), not ignored.
  std::vector<std::string> fault_events;
  /// Whether event `e` (an index into `events`) is a fault event.
  bool is_fault_event(int e) const;
  friend bool operator==(const PrimitiveType&, const PrimitiveType&) = default;
};

// ---- automaton ------------------------------------------------------------------------------

/// A continuous state variable (VAR), shared by every node whose type declares it.
/// The name of the built-in time-in-node clock (language.md 5.6).
inline constexpr const char* kClockName = "t_node";

struct Variable {
  std::string name;
  Dim dim;
  std::optional<Range> range;  // declared range (SI), if any
  SourceLoc loc;
  /// The time-in-node clock `t_node` (kClockName): flow 1 and reset 0 in every node.
  bool builtin = false;
  friend bool operator==(const Variable&, const Variable&) = default;
};

/// A bounded disturbance (INPUT) of one node's type.
struct Input {
  std::string name;
  Dim dim;
  Range range;
  SourceLoc loc;
  friend bool operator==(const Input&, const Input&) = default;
};

/// The value a node gives one parameter of its type, after defaults, folded to SI.
struct ParamValue {
  std::string name;
  ParamKind kind = ParamKind::Quantity;
  double number = 0.0;          // Quantity (SI), Int, Bool (0/1)
  std::vector<double> numbers;  // a list value `[a, b, c]` (SI)
  std::string symbol;           // Symbol
  Dim dim;
  bool is_default = false;  // not written in the node: the declared default
  SourceLoc loc;            // the assignment in the node, or the PARAM declaration
  friend bool operator==(const ParamValue&, const ParamValue&) = default;
};

struct Flow {
  int var = -1;  // x_var' = rhs
  Expr rhs;
  SourceLoc loc;
  friend bool operator==(const Flow&, const Flow&) = default;
};

struct Reset {
  int var = -1;  // x_var := value, evaluated on entry after the range resets (language.md 5.6)
  Expr value;
  SourceLoc loc;
  friend bool operator==(const Reset&, const Reset&) = default;
};

/// `ENTRY x IN [lo, hi];`: on entry x takes some value in [lo, hi], the bounds evaluated in the
/// pre-state (a nondeterministic reset: the analyses take every value, a run one of them).
struct RangeReset {
  int var = -1;
  Expr lo, hi;
  SourceLoc loc;
  friend bool operator==(const RangeReset&, const RangeReset&) = default;
};

/// The one value a run takes for a range reset (the runtime's model primitives, the simulator,
/// reach's counterexample runs): the held value clamped into [lo, hi], so a run that enters
/// with its value inside keeps it and INIT sweeps still vary it. nullopt when the range is empty
/// or undefined (lo > hi, NaN): no behaviour of the model exists, the run faults.
inline std::optional<double> range_reset_choice(double held, double lo, double hi) {
  if (!(lo <= hi)) return std::nullopt;
  if (!(held >= lo)) return lo;  // NaN held: lo
  return held > hi ? hi : held;
}

struct Event {
  std::string name;
  std::optional<Expr> guard;  // absent: sensor-driven (may fire at any time in analysis)
  SourceLoc loc;              // the EVENT declaration
  /// Declared `FAULT EVENT`: without a TRANSITION in the node it is a fault stop, not ignored.
  bool fault = false;
  friend bool operator==(const Event&, const Event&) = default;
};

struct Transition {
  int event = -1;         // index into Node::events
  int target = kEndNode;  // index into Program::nodes, or kEndNode
  SourceLoc loc;          // the TRANSITION[...] line
  friend bool operator==(const Transition&, const Transition&) = default;
};

struct Node {
  std::string name;
  std::string type;  // PrimitiveType::name
  int type_index = -1;
  std::vector<ParamValue> params;
  std::vector<Input> inputs;
  std::vector<Flow> flows;
  std::vector<Reset> entry;
  /// Applied first on entry (reading the pre-state); `entry` then reads their chosen values.
  std::vector<RangeReset> entry_ranges;
  std::optional<Expr> invariant;  // absent: TRUE
  std::vector<Event> events;      // in the type's declaration order
  std::vector<Transition> transitions;
  SourceLoc loc;  // the BEGIN ... END block
  SourceLoc name_loc;
  friend bool operator==(const Node&, const Node&) = default;
};

// ---- properties ---------------------------------------------------------------------------

struct InitRange {
  int var = -1;
  Range range;  // a point when lo == hi
  SourceLoc loc;
  friend bool operator==(const InitRange&, const InitRange&) = default;
};

struct SafeProperty {
  std::string label;  // may be empty
  Expr predicate;     // may use InNode
  SourceLoc loc;
  friend bool operator==(const SafeProperty&, const SafeProperty&) = default;
};

struct ReachProperty {
  int node = kEndNode;
  double within_s = 0.0;
  SourceLoc loc;
  friend bool operator==(const ReachProperty&, const ReachProperty&) = default;
};

/// A stability-sweep axis: a VAR (node < 0... see `var`) or a node parameter.
struct SweepAxis {
  int var = -1;   // set when the axis is a VAR
  int node = -1;  // set with `param` when the axis is Node.Param
  std::string param;
  Range range;
  int steps = 0;
  SourceLoc loc;
  friend bool operator==(const SweepAxis&, const SweepAxis&) = default;
};

struct Verify {
  std::vector<InitRange> init;
  std::optional<double> horizon_s;
  std::vector<SafeProperty> safe;
  std::vector<ReachProperty> reach;
  std::vector<SweepAxis> sweeps;
  SourceLoc loc;
  friend bool operator==(const Verify&, const Verify&) = default;
};

namespace detail {
/// Storage behind Program::names(): the spans it returns point here. Not part of the value of a
/// Program: copies start empty and operator== ignores it. Refreshed (under a lock) in place, so
/// spans from earlier calls stay valid while the program lives and its names do not change.
struct NameCache {
  NameCache() = default;
  NameCache(const NameCache&) {}
  NameCache& operator=(const NameCache&) { return *this; }
  friend bool operator==(const NameCache&, const NameCache&) { return true; }

  mutable std::mutex mutex;
  mutable std::vector<std::string> variables;
  mutable std::vector<std::string> nodes;
  mutable std::vector<std::vector<std::string>> inputs;  // per node
};
}  // namespace detail

struct Program {
  int schema_version = kSchemaVersion;
  std::vector<std::string> files;  // SourceLoc::file indexes this; files[0] is the spec
  Interface interface;
  std::vector<PrimitiveType> types;
  std::vector<Variable> variables;
  std::vector<Node> nodes;
  int initial_node = -1;
  SourceLoc initial_loc;
  std::optional<Verify> verify;

  /// Index of the node called `name`, kEndNode for "End", or nullopt.
  std::optional<int> find_node(const std::string& name) const;
  std::optional<int> find_variable(const std::string& name) const;
  /// "End" for kEndNode, else the node's name.
  const std::string& node_name(int index) const;
  /// Names for printing expressions of node `node` (its inputs; -1: none), O(nodes) a call (a
  /// loop takes ir::ProgramNames); spans valid while the program lives and names do not change.
  ExprNames names(int node = -1) const;

  friend bool operator==(const Program&, const Program&) = default;

  detail::NameCache name_cache_;  // internal: storage for names(); not part of the value
};

}  // namespace mmca::ir
