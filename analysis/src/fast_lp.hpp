// The exact decision procedure's presolve and float filter mirrored in double precision
// (internal to linear.cpp; fast_lp.cpp).
//
// find_point's exact path (linear.cpp, presolve.cpp) spends most of its time building rational
// boxes and rows for systems that its presolve or its verified float filter then settles.
// fast_find_point runs the same steps on doubles wherever a number is a double EXACTLY (bounds
// -c/a checked with an FMA residual, sums with error-free transformations); a bound that is not
// one (1/3, a threshold plus a half-width that needs 56 bits) is kept as its rational, with the
// exact path's own outward images and get_d, and compared exactly. Every sign is taken with the
// same rigorous error bounds (float_signs.hpp) as the exact path. So whatever it decides is what
// the exact path decides, with the same point (the same box centre, or the same float simplex
// output, which gets bit-identical inputs); an emptiness certificate is proved by a rigorous
// lower bound in double precision instead of a rational sum. Anything it cannot follow exactly
// (a coefficient that is not a double, a sign too close to call, an equality on several
// variables, a system for CGAL) returns nullopt, and the caller runs the exact path from the
// start.
#pragma once

#include <optional>
#include <span>

#include "mmca/analysis/linear.hpp"

namespace mmca::analysis::detail {

/// find_point's answer on the conjunction of `parts` (no equality on two or more variables), or
/// nullopt when the double mirror cannot follow the exact path. Counts in lp_stats() exactly as
/// the exact path would (systems, presolved, filtered) when it answers, and nothing otherwise.
std::optional<FeasibleResult> fast_find_point(int num_vars,
                                              std::span<const std::span<const LinAtom>> parts,
                                              PointKind kind);

}  // namespace mmca::analysis::detail
