// Runtime monitors: what was verified, checked on the running robot every cycle. For the node the
// automaton is in, its INVARIANT (split into its AND-ed atoms) is evaluated on the automaton's
// continuous state, where a VAR named `<sensor channel>_<i>` (e.g. `arm_2`) takes the measured
// value of element i of that channel (0-based) instead of the model's. Leaving the invariant is
// a fault (safe stop) whose message names the node, the atom, the variable, the bound and the
// value. Atoms that use a node INPUT (a disturbance the runtime does not know) are not monitored
// and counted. Compiled once (ir::CompiledExpr); check() neither allocates nor throws.
#pragma once

#include <array>
#include <span>
#include <string>
#include <vector>

#include "mmca/ir/expr.hpp"
#include "mmca/ir/ir.hpp"
#include "mmca/runtime/state.hpp"

namespace mmca::runtime {

class Monitor {
 public:
  Monitor() = default;
  /// Compiles every node's invariant against the sensor layout `sensors`.
  Monitor(const ir::Program& program, std::span<const ChannelSpec> sensors);

  /// Checks the invariant of `node` (ignored for End or -1) on `model_state` with the measured
  /// bindings taken from `measured`. True when it holds; else `message` (NUL-terminated,
  /// truncated to fit) says what left it.
  bool check(int node, std::span<const double> model_state, const State& measured,
             std::span<char> message) const;

  /// Atoms monitored, and atoms left out because they use a node input.
  int monitored_atoms() const { return monitored_; }
  int skipped_atoms() const { return skipped_; }
  /// VARs bound to measured values ("arm_2 <- arm[2]").
  const std::vector<std::string>& bindings() const { return binding_names_; }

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
  mutable std::vector<double> x_;  // scratch: model state with the bindings applied
  int monitored_ = 0;
  int skipped_ = 0;
};

}  // namespace mmca::runtime
