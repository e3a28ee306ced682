// Predicates of the IR as unions of conjunctions of atoms, exactly where that is possible.
//
// A guard, invariant or SAFE predicate is rewritten to disjunctive normal form over atoms
// `f rel 0` (rel one of <=, <, ==). Negation is pushed to the comparisons (NOT (a <= b) is
// b < a). Arithmetic that is affine over the space (the program's variables, then the node's
// inputs) is converted exactly to rationals; abs, min and max of affine terms are split into
// linear pieces (abs(e) = e where e >= 0, -e where e <= 0; the pieces are closed and agree on
// their common boundary, so the rewriting is exact). An atom whose arithmetic is not piecewise
// affine stays a nonlinear atom holding its expression. Nothing here rounds.
#pragma once

#include <cstddef>
#include <optional>
#include <utility>
#include <vector>

#include "mmca/analysis/linear.hpp"
#include "mmca/ir/expr.hpp"

namespace mmca::analysis {

/// The index space of the atoms of one node: Program::variables first, then the node's inputs.
struct Space {
  int num_vars = 0;
  int num_inputs = 0;
  int size() const { return num_vars + num_inputs; }
};

/// f rel 0. `lin` is set when f is affine over the space (exactly); otherwise `f` holds the
/// expression (lhs - rhs) and the atom is nonlinear.
struct Atom {
  Rel rel = Rel::Le;
  std::optional<LinExpr> lin;
  ir::Expr f;
  bool linear() const { return lin.has_value(); }
};

/// A conjunction of atoms (no atoms: TRUE).
struct Cell {
  std::vector<Atom> atoms;
  bool linear() const;
  /// The linear atoms as LinAtoms over the space.
  std::vector<LinAtom> linear_atoms() const;
};

/// A union of cells (no cells: FALSE). `complete` is false when the rewriting was cut off at the
/// cell limit: then `cells` must not be used.
struct Dnf {
  std::vector<Cell> cells;
  bool complete = true;
  bool linear() const;
  bool is_false() const { return complete && cells.empty(); }
  bool is_true() const;
};

inline constexpr std::size_t kDefaultMaxCells = 256;

/// DNF of `predicate` (or of NOT predicate when `negate`). Throws std::invalid_argument for a
/// non-predicate expression.
Dnf to_dnf(const ir::Expr& predicate, const Space& space, bool negate = false,
           std::size_t max_cells = kDefaultMaxCells);
/// {to_dnf(predicate, space, false, max_cells), to_dnf(predicate, space, true, max_cells)}, the
/// affine pieces of each comparison's operands built once for both.
std::pair<Dnf, Dnf> to_dnf_pair(const ir::Expr& predicate, const Space& space,
                                std::size_t max_cells = kDefaultMaxCells);

/// The exact affine form of an arithmetic expression over the space, if it is affine.
std::optional<LinExpr> exact_affine(const ir::Expr& e, const Space& space);

/// A piece of a piecewise-affine expression: `value` on the closed region `conditions`.
struct Piece {
  std::vector<LinAtom> conditions;
  LinExpr value;
};
/// The two walks of an affine expression, exposed for the test that compares them (they must
/// give the same exact LinExpr, or both nothing): the one-LinExpr walk that exact_affine and
/// the DNF builder take first (nullopt wherever a case split would be needed), and the piece
/// lists' walk (pieces_of with one piece allowed, its single unconditioned piece).
std::optional<LinExpr> affine_walk(const ir::Expr& e, const Space& space);
std::optional<LinExpr> pieces_walk(const ir::Expr& e, const Space& space);

/// The pieces of a piecewise-affine expression (abs/min/max of affine terms), nullopt if the
/// expression is not piecewise affine or has more than `max_pieces` pieces.
std::optional<std::vector<Piece>> affine_pieces(const ir::Expr& e, const Space& space,
                                                std::size_t max_pieces = kDefaultMaxCells);

/// a AND b (cells multiplied); incomplete past max_cells.
Dnf conjoin(const Dnf& a, const Dnf& b, std::size_t max_cells = kDefaultMaxCells);
/// a OR b.
Dnf disjoin(const Dnf& a, const Dnf& b, std::size_t max_cells = kDefaultMaxCells);

/// Evaluates an atom at a point of the space in exact arithmetic (linear atoms) or in double
/// (nonlinear atoms, through ir::CompiledExpr).
bool atom_holds(const Atom& atom, std::span<const double> x, std::span<const double> u);

/// Replaces every InNode leaf by the constant TRUE/FALSE of "the automaton is in `node`".
ir::Expr bind_node(const ir::Expr& e, int node);

}  // namespace mmca::analysis
