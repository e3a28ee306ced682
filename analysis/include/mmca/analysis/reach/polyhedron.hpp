// Polyhedra { x : a_i . x rel_i b_i } with exact rational constraints (linear.hpp), the shape of
// guards and invariants. Emptiness, support and the interval hull are decided by the exact LP
// of the guard pass (linear.hpp: presolve, verified float filter, CGAL), so a "no intersection"
// answer is a proof; the zonotope questions are asked exactly too: x = c + G b has dyadic
// coefficients, so a zonotope's constraints in b convert to rationals without error.
#pragma once

#include <optional>
#include <vector>

#include "mmca/analysis/linear.hpp"
#include "mmca/analysis/reach/box.hpp"
#include "mmca/analysis/reach/convex_set.hpp"
#include "mmca/analysis/reach/zonotope.hpp"

namespace mmca::analysis::reach {

class Polyhedron {
 public:
  Polyhedron() = default;
  /// Constraints `e rel 0` over x_0 .. x_{n-1}.
  Polyhedron(Eigen::Index n, std::vector<LinAtom> atoms);
  /// The box as a polyhedron.
  static Polyhedron from_box(const Box& box);

  Eigen::Index dim() const { return n_; }
  const std::vector<LinAtom>& atoms() const { return atoms_; }
  /// Exact: the (strict) constraints have a common solution.
  bool is_empty() const;
  /// Upper bound of the support function (exact optimum rounded up; +inf when unbounded,
  /// -inf when empty). Strict constraints are relaxed to their closure.
  double support(const Eigen::VectorXd& d) const;
  Box interval_hull() const;
  bool contains(const Eigen::VectorXd& x) const;

 private:
  Eigen::Index n_ = 0;
  std::vector<LinAtom> atoms_;
};

static_assert(ConvexSet<Polyhedron>);

/// Exact sup { e(x) : x in Z } of an affine form over Z's coordinates:
/// e(c) + sum_j |e_lin . g_j| in rationals.
Rational exact_sup(const LinExpr& e, const Zonotope& z);
/// Whether every point of Z satisfies the atom (exact).
bool holds_on(const LinAtom& atom, const Zonotope& z);
/// Whether some point of Z satisfies the atom (exact, one-atom test).
bool meets(const LinAtom& atom, const Zonotope& z);

/// The constraints of Z ∩ P over the generator coefficients b (b_j in [-1, 1]).
std::vector<LinAtom> constraints_in_generators(const Zonotope& z, std::span<const LinAtom> atoms);
/// Exact: Z ∩ P is nonempty.
bool intersects(const Zonotope& z, std::span<const LinAtom> atoms);
/// The interval hull of Z ∩ P (exact LP bounds rounded outward), nullopt when it is empty.
/// Strict constraints are relaxed to their closure (the hull of the closure contains the set).
std::optional<Box> intersection_hull(const Zonotope& z, std::span<const LinAtom> atoms);

}  // namespace mmca::analysis::reach
