// Runtime monitors: what was verified, checked on the running robot every cycle. For the node the
// automaton is in, its INVARIANT (split into its AND-ed atoms) is evaluated on the automaton's
// continuous state, where a VAR named `<sensor channel>_<i>` (e.g. `arm_2`) takes the measured
// value of element i of that channel (0-based) instead of the model's. Leaving the invariant is
// a fault (safe stop) whose message names the node, the atom, the variable, the bound and the
// value. Atoms that use a node INPUT (a disturbance the runtime does not know) are not monitored
// and counted. Compiled once (ir::CompiledExpr); check() neither allocates nor throws.
//
// Verified bounds (VerifiedBounds, from a certificate whose reach pass was complete): for every
// node, the interval hull of the states the reachability analysis proved the automaton can be
// in while in that node, up to the analysis horizon. While the automaton's elapsed time is
// within the horizon, a variable outside its node's interval (widened by kBoundSlack for the
// runtime's RK4 truncation error), or the automaton in a node the analysis proved unreachable,
// is a violation: the robot left what was verified. After the horizon the bounds prove nothing
// and are not checked (the invariants still are).
#pragma once

#include <array>
#include <span>
#include <string>
#include <vector>

#include "mmca/ir/expr.hpp"
#include "mmca/ir/ir.hpp"
#include "mmca/runtime/state.hpp"

namespace mmca::runtime {

/// Per-node state bounds proved by reachability at one cycle rate (see above).
struct VerifiedBounds {
  double horizon_s = 0.0;  // the bounds hold for elapsed times in [0, horizon_s]
  double rate_hz = 0.0;    // the cycle rate the analysis assumed (0: continuous time)
  struct Bound {
    int var = -1;  // index into Program::variables
    double lo = 0.0, hi = 0.0;
  };
  struct NodeBounds {
    bool reached = false;  // false: proved unreachable before the horizon
    std::vector<Bound> bounds;
  };
  std::vector<NodeBounds> nodes;  // per Program::nodes
};

/// Slack of a verified bound b: |x - b| up to kBoundSlack * (1 + |b|) is not a violation.
inline constexpr double kBoundSlack = 1e-7;

class Monitor {
 public:
  Monitor() = default;
  /// Compiles every node's invariant against the sensor layout `sensors`, and takes `bounds`
  /// (may be null). Throws std::invalid_argument when `bounds` does not fit `program`.
  Monitor(const ir::Program& program, std::span<const ChannelSpec> sensors,
          const VerifiedBounds* bounds = nullptr);

  /// Checks the invariant of `node` (ignored for End or -1) on `model_state` with the measured
  /// bindings taken from `measured`, then, while `elapsed_s` <= the horizon, the verified
  /// bounds. True when all hold; else `message` (NUL-terminated, truncated) says what failed.
  bool check(int node, std::span<const double> model_state, const State& measured,
             std::span<char> message, double elapsed_s = 0.0) const;

  /// Atoms monitored, and atoms left out because they use a node input.
  int monitored_atoms() const { return monitored_; }
  int skipped_atoms() const { return skipped_; }
  /// VARs bound to measured values ("arm_2 <- arm[2]").
  const std::vector<std::string>& bindings() const { return binding_names_; }
  /// Verified bounds checked (0 without VerifiedBounds) and their horizon, s.
  int bounded_variables() const { return bounded_; }
  bool has_bounds() const { return has_bounds_; }
  double bounds_horizon_s() const { return bounds_.horizon_s; }

 private:
  struct Atom {
    ir::CompiledExpr holds;
    ir::CompiledExpr lhs, rhs;  // for the message: both sides of a comparison
    bool comparison = false;
    std::string text;  // "g <= 1"
    std::string lhs_text;
  };
  struct Binding {
    int var = -1, channel = -1, element = -1;
  };
  std::vector<std::vector<Atom>> nodes_;
  std::vector<Binding> bindings_;
  std::vector<std::string> binding_names_;
  std::vector<std::string> node_names_;
  bool check_bounds(int node, double elapsed_s, std::span<char> message) const;

  mutable std::vector<double> x_;  // scratch: model state with the bindings applied
  std::vector<std::string> var_names_;
  VerifiedBounds bounds_;
  bool has_bounds_ = false;
  int monitored_ = 0;
  int skipped_ = 0;
  int bounded_ = 0;
};

}  // namespace mmca::runtime
