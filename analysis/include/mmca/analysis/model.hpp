// The analysis model of a compiled program: every guard, invariant, flow and reset in exact
// linear form where it is one, and for every node the set of states in which it can be entered
// and the set of states in which it can be (section 5 of the language: may-semantics).
//
// Entry set of node N (a union of DomainCells):
//   - for the initial node: the VERIFY INIT box intersected with the declared ranges (a variable
//     without INIT: its whole range), then the node's entry resets; when the node's invariant
//     reads a variable without INIT, the result is also intersected with the invariant: runs
//     are assumed to start inside it (the set before that is kept in `initial`);
//   - for every transition M --e--> N: the states z in ranges ∩ Inv_M ∩ guard_e;
//   then the entry resets of N: first each range reset x_r IN [lo_r(z), hi_r(z)] gives a fresh
//   value w_r with lo_r(z) <= w_r <= hi_r(z) (z' = z with z'_r = w_r), then x_i := R_i(z') for a
//   reset variable, x_i := z'_i for the others.
// Domain of N (where it can be while active): the entry set with every variable that flows in N
// freed (a variable without a flow keeps its entry value), intersected with ranges ∩ Inv_N.
// Both are sound over-approximations; a constraint that is not linear is dropped (the cell is
// then marked inexact), so a proof of emptiness is always sound and a witness found in an
// inexact cell is checked by evaluating the original predicates before it is reported.
//
// A DomainCell is a parametrized polyhedron: x = X(w) for base variables w subject to linear
// constraints; keeping resets as substitutions (not equations) keeps the LPs small.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "mmca/analysis/linear.hpp"
#include "mmca/analysis/predicate.hpp"
#include "mmca/ir/ir.hpp"

namespace mmca::analysis {

struct DomainCell {
  int num_base = 0;
  std::vector<LinExpr> x;    // state, one affine form over w per program variable
  std::vector<LinExpr> pre;  // the pre-state of the jump (per program variable)
  std::vector<LinAtom> constraints;
  int source_node = -1;   // node the cell was entered from; -1 for the VERIFY initial set
  int source_event = -1;  // event of source_node
  bool exact = true;      // no constraint was dropped
  /// The initial set intersected with the initial node's invariant because the invariant reads
  /// a variable without a VERIFY INIT range (the run is assumed to start inside it).
  bool assumed_invariant = false;

  /// Appends a base variable with optional bounds; returns its index.
  int add_base(const std::optional<ir::Range>& range);
  /// Maps the atoms of a node's space (vars, then that node's inputs) to the base variables:
  /// appends one base variable per input, bounded by the input's range.
  std::vector<LinExpr> bind_space(const ir::Node& node);
};

struct EventModel {
  bool guarded = false;  // has a WHEN (else sensor-driven: may fire at any time)
  Dnf guard;             // over the node's space
  Dnf not_guard;
  int transition = -1;  // index into Node::transitions, -1 when unmapped
  int target = ir::kEndNode;
  /// An unmapped fault event (FAULT EVENT without a TRANSITION): where it is taken the automaton
  /// stops on the fault path, a terminal that is not End (language.md 5.6); not ignored.
  bool fault_stop = false;
};

struct NodeModel {
  Space space;
  bool has_invariant = false;
  Dnf invariant;  // TRUE when absent
  Dnf not_invariant;
  std::vector<EventModel> events;
  /// x_i' over the node's space: zero for a variable without a flow; nullopt if not affine.
  std::vector<std::optional<LinExpr>> flow;
  std::vector<bool> flowing;  // the variable changes in this node (a flow other than 0)
  /// Reset value per variable, over the state after the range resets (language.md 5.6): the
  /// pre-state, with each range-reset variable at its chosen value. nullopt = not reset.
  std::vector<std::optional<LinExpr>> reset;
  std::vector<bool> reset_nonlinear;  // reset present but not affine
  /// `ENTRY x IN [lo, hi]`, per variable: the bounds over the pre-state (nullopt: not affine,
  /// that side is dropped and the cell is inexact).
  std::vector<bool> ranged;
  std::vector<std::optional<LinExpr>> range_lo, range_hi;

  /// Only when the node has a range reset: the states from which it can be entered (x = the
  /// pre-state, one cell per entry source), for the check that no range is empty there.
  std::vector<DomainCell> pre_entry;
  std::vector<DomainCell> entry;   // entry set
  std::vector<DomainCell> domain;  // where the node can be
  bool entered = false;            // has an entry source at all (initial or a transition)
  /// The initial node only: the VERIFY initial set after the entry resets, before the
  /// assumption that the run starts inside the invariant (empty cells pruned). When the entry
  /// set from it is empty but this is not, every initial state violates the invariant.
  std::vector<DomainCell> initial;
  bool initial_assumed = false;  // the entry set from `initial` was intersected with Inv_N
};

struct ModelOptions {
  std::size_t max_cells = kDefaultMaxCells;
  std::size_t max_domain_cells = 512;  // per node, beyond: the invariant is dropped
};

struct ProgramModel {
  const ir::Program* program = nullptr;
  int num_vars = 0;
  std::vector<LinAtom> ranges;  // declared ranges over the variables
  /// Per variable: VERIFY INIT gives its initial range. In the initial cells the base variable
  /// of the pre-state of variable i is i.
  std::vector<bool> init_covered;
  std::vector<NodeModel> nodes;
};

ProgramModel build_model(const ir::Program& program, const ModelOptions& options = {});

/// The constraints of `cell` with the atoms of `cell_atoms` (over the node's space) bound by `map`.
void add_atoms(std::vector<LinAtom>& out, std::span<const LinAtom> atoms,
               std::span<const LinExpr> map);

/// The linear atoms of a DNF cell, bound by `map` (nonlinear atoms are skipped).
void add_atoms(std::vector<LinAtom>& out, const Cell& cell, std::span<const LinExpr> map);

/// Evaluates a point of a cell: x_i = X_i(w) (exact) rounded to double.
std::vector<double> state_at(const std::vector<LinExpr>& x, std::span<const Rational> w);

/// Whether every range holds at x (double point, exact comparison).
bool in_ranges(const ir::Program& program, std::span<const double> x);

}  // namespace mmca::analysis
